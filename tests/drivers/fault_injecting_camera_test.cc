#include "drivers/fault_injecting_camera.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "drivers/pattern/pattern_camera.h"
#include "support/error_of.h"
#include "support/stepping_clock.h"

namespace robotd::drivers {
namespace fault_injecting_camera_test {

using test_support::ErrorOf;
using test_support::SteppingClock;
using ::testing::HasSubstr;

// A pattern camera (64x48 at 10 Hz) behind the fault switch, on a clock that moves only when slept on.
class FaultInjectingCameraTest : public ::testing::Test {
 protected:
  FaultInjectingCameraTest() {
    PatternCameraOptions options;
    options.width_px = 64;
    options.height_px = 48;
    options.rate_hz = 10;
    FaultInjectingCameraOptions faulty;
    faulty.reconnect_period_s = 0.5;
    camera_ = std::make_unique<FaultInjectingCamera>(std::make_unique<PatternCamera>(options, clock_),
                                                     faults_, clock_, faulty);
  }

  std::shared_ptr<SteppingClock> clock_ = std::make_shared<SteppingClock>();
  std::shared_ptr<CameraFaultSwitch> faults_ = std::make_shared<CameraFaultSwitch>();
  std::unique_ptr<FaultInjectingCamera> camera_;
};

TEST(CameraFaultNames, RoundTripAndRefuseUnknownOnes) {
  for (const std::string& name : CameraFaultNames()) {
    const std::optional<CameraFault> fault = ParseCameraFault(name);
    ASSERT_TRUE(fault.has_value()) << name;
    EXPECT_EQ(CameraFaultName(*fault), name);
  }
  EXPECT_EQ(CameraFaultNames().size(), 4u);
  EXPECT_FALSE(ParseCameraFault("unplug").has_value());
  EXPECT_FALSE(ParseCameraFault("").has_value());
}

TEST(FaultInjectingCameraOptions, CheckNamesTheField) {
  FaultInjectingCameraOptions options;
  options.reconnect_period_s = 0;
  EXPECT_THAT(test_support::CheckErrorOf(options), HasSubstr("reconnect_period_s"));
}

TEST_F(FaultInjectingCameraTest, WithoutAFaultItIsTheWrappedCamera) {
  EXPECT_EQ(camera_->Kind(), "pattern");
  EXPECT_FALSE(camera_->Health().connected);
  camera_->Open();
  EXPECT_TRUE(camera_->Health().connected);
  const std::optional<Frame> frame = camera_->Grab(Seconds(1));
  ASSERT_TRUE(frame.has_value());
  EXPECT_EQ(frame->image.cols, 64);
  EXPECT_EQ(frame->image.rows, 48);
  EXPECT_EQ(camera_->Info().width_px, 64);
  camera_->Close();
  EXPECT_FALSE(camera_->Health().connected);
  EXPECT_THAT(ErrorOf<DriverError>([&] { camera_->Grab(Seconds(0.1)); }), HasSubstr("not open"));
}

TEST_F(FaultInjectingCameraTest, AStalledCameraAnswersButDeliversNothingUntilHealed) {
  camera_->Open();
  ASSERT_TRUE(camera_->Grab(Seconds(1)));
  faults_->Set(CameraFault::kStall);
  const Seconds before = clock_->Now();
  for (int i = 0; i < 5; ++i) EXPECT_FALSE(camera_->Grab(Seconds(0.25)).has_value());
  EXPECT_NEAR((clock_->Now() - before).count(), 1.25, 1e-9);  // each grab waited its whole timeout
  EXPECT_TRUE(camera_->Health().connected);                   // a stall is not a disconnect
  faults_->Set(CameraFault::kNone);
  const std::optional<Frame> frame = camera_->Grab(Seconds(1));
  ASSERT_TRUE(frame.has_value());
  EXPECT_EQ(frame->image.rows, 48);
}

TEST_F(FaultInjectingCameraTest, WrongSizeFramesDifferFromTheNegotiatedSize) {
  camera_->Open();
  faults_->Set(CameraFault::kWrongSize);
  const std::optional<Frame> frame = camera_->Grab(Seconds(1));
  ASSERT_TRUE(frame.has_value());
  EXPECT_EQ(frame->image.cols, 64);
  EXPECT_EQ(frame->image.rows, 24);
  EXPECT_EQ(camera_->Info().height_px, 48);  // what was negotiated does not change
  faults_->Set(CameraFault::kNone);
  EXPECT_EQ(camera_->Grab(Seconds(1))->image.rows, 48);
}

TEST_F(FaultInjectingCameraTest, AVanishedCameraIsLostThenReconnectedAtTheIntervalOnceHealed) {
  camera_->Open();
  ASSERT_TRUE(camera_->Grab(Seconds(1)));
  faults_->Set(CameraFault::kVanish);
  EXPECT_THAT(ErrorOf<DriverError>([&] { camera_->Grab(Seconds(0.25)); }), HasSubstr("vanish"));
  DeviceHealth health = camera_->Health();
  EXPECT_FALSE(health.connected);
  EXPECT_THAT(health.last_error, HasSubstr("vanish"));
  EXPECT_EQ(health.errors, 1u);
  // Gone: grabs try to reconnect and fail, quietly (nullopt), counted as the same outage.
  for (int i = 0; i < 4; ++i) EXPECT_FALSE(camera_->Grab(Seconds(0.25)).has_value());
  health = camera_->Health();
  EXPECT_FALSE(health.connected);
  EXPECT_EQ(health.errors, 1u);
  EXPECT_EQ(health.reconnects, 0u);
  faults_->Set(CameraFault::kNone);
  // Back within one reconnect interval, counted as a reconnect, and streaming again.
  const Seconds healed = clock_->Now();
  std::optional<Frame> frame;
  for (int i = 0; i < 10 && !frame; ++i) frame = camera_->Grab(Seconds(0.25));
  ASSERT_TRUE(frame.has_value());
  EXPECT_LE((clock_->Now() - healed).count(), 0.5 + 0.25 + 0.1 + 1e-9);
  health = camera_->Health();
  EXPECT_TRUE(health.connected);
  EXPECT_EQ(health.reconnects, 1u);
  EXPECT_TRUE(health.last_error.empty());
}

TEST_F(FaultInjectingCameraTest, ACameraVanishedAtStartUpFailsOpenAndComesBackInGrab) {
  faults_->Set(CameraFault::kVanish);
  EXPECT_THAT(ErrorOf<DriverError>([&] { camera_->Open(); }), HasSubstr("no such device"));
  EXPECT_FALSE(camera_->Health().connected);
  EXPECT_FALSE(camera_->Grab(Seconds(0.25)).has_value());
  faults_->Set(CameraFault::kNone);
  std::optional<Frame> frame;
  for (int i = 0; i < 10 && !frame; ++i) frame = camera_->Grab(Seconds(0.25));
  ASSERT_TRUE(frame.has_value());
  EXPECT_TRUE(camera_->Health().connected);
  EXPECT_EQ(camera_->Health().reconnects, 0u);  // the first connection is not a reconnect
}

}  // namespace fault_injecting_camera_test
}  // namespace robotd::drivers
