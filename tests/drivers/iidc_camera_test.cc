#include "drivers/iidc/iidc_camera.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <atomic>
#include <numeric>
#include <thread>

#include "support/error_of.h"
#include "tests/drivers/support/camera_test_support.h"
#include "tests/drivers/support/iidc_fake_bus.h"

namespace robotd::drivers {
namespace iidc_camera_test {
using ::robotd::test_support::ErrorOf;
using ::robotd::test_support::InOrder;

using fakes::DfwVl500;
using fakes::FakeFrameLuma;
using fakes::FakeIidcCameraSpec;
using fakes::FakeIidcWorld;
using ::testing::HasSubstr;

class IidcCameraTest : public ::testing::Test {
 protected:
  std::unique_ptr<IidcCamera> MakeCamera(IidcCameraOptions options = {}) {
    return std::make_unique<IidcCamera>(options, world_->BusFactory(), world_->clock());
  }
  // The error of opening a camera with the default options as `change` modifies them.
  std::string OpenError(const std::function<void(IidcCameraOptions&)>& change) {
    IidcCameraOptions options;
    change(options);
    return ErrorOf([&] { MakeCamera(options)->Open(); });
  }
  // Opens a camera, lets the bus deliver `frames` frames, and grabs (the newest) one.
  std::optional<Frame> OpenDeliverGrab(std::unique_ptr<IidcCamera>& camera, int frames,
                                       IidcCameraOptions options = {}) {
    camera = MakeCamera(options);
    camera->Open();
    world_->Deliver(frames);
    return camera->Grab(Seconds(0.5));
  }
  Seconds Now() const { return world_->clock()->Now(); }
  static uint8_t Luma(const Frame& frame) { return frame.image.at<cv::Vec3b>(10, 10)[1]; }

  std::unique_ptr<FakeIidcWorld> world_ = std::make_unique<FakeIidcWorld>();
};

TEST_F(IidcCameraTest, OpensWithTheDocumentedSequenceAndDefaults) {
  auto camera = MakeCamera();
  camera->Open();
  EXPECT_TRUE(InOrder(world_->Calls(), {"enumerate", "camera_new 0800460200060121", "get_supported_modes",
                                        "get_supported_framerates", "feature_get_all", "transmission off",
                                        "operation_mode legacy", "iso_speed 400", "video_mode 640x480_yuv422",
                                        "framerate 30", "capture_setup 4", "transmission on"}))
      << ::testing::PrintToString(world_->Calls());
  EXPECT_FALSE(world_->Called("camera_reset"));
  EXPECT_TRUE(camera->Health().connected);
  const CameraInfo info = camera->Info();
  EXPECT_EQ(info.width_px, 640);
  EXPECT_EQ(info.height_px, 480);
  EXPECT_EQ(info.rate_hz, 30);
  EXPECT_EQ(camera->Kind(), "iidc");
  camera->Close();
  EXPECT_TRUE(InOrder(world_->Calls(), {"transmission on", "transmission off", "capture_stop",
                                        "iso_release_all", "camera_free"}));
  EXPECT_FALSE(camera->Health().connected);
  EXPECT_THROW(camera->Grab(Seconds(0.1)), DriverError);
}

TEST_F(IidcCameraTest, SelectsByGuidAndListsTheCamerasFoundOtherwise) {
  FakeIidcCameraSpec second = DfwVl500();
  second.id.guid = 0x00b09d0100aabbccULL;
  world_ = std::make_unique<FakeIidcWorld>(std::vector<FakeIidcCameraSpec>{DfwVl500(), second});
  IidcCameraOptions options;
  options.guid = 0x00b09d0100aabbccULL;
  auto camera = MakeCamera(options);
  camera->Open();
  EXPECT_TRUE(world_->Called("camera_new 00b09d0100aabbcc"));
  EXPECT_FALSE(world_->Called("camera_new 0800460200060121"));

  options.guid = 0x1234;
  const std::string error = ErrorOf([&] { MakeCamera(options)->Open(); });
  EXPECT_THAT(error, HasSubstr("no camera with GUID 0000000000001234"));
  EXPECT_THAT(error, HasSubstr("0800460200060121, 00b09d0100aabbcc"));
}

TEST_F(IidcCameraTest, AnUnsupportedModeIsAnErrorListingTheSupportedOnes) {
  const std::string error = OpenError([](auto& o) { o.video_mode = IidcVideoMode::k1024x768Yuv422; });
  EXPECT_THAT(error, HasSubstr("1024x768_yuv422 is not supported by DFW-VL500 2.30"));
  EXPECT_THAT(error, HasSubstr("320x240_yuv422, 640x480_yuv422, 640x480_mono8"));
  EXPECT_EQ(world_->CountCalls("video_mode"), 0);  // nothing was changed on the camera
  EXPECT_EQ(world_->CountCalls("capture_setup"), 0);
  EXPECT_THAT(OpenError([](auto& o) { o.video_mode = IidcVideoMode::kFormat7_0; }),
              HasSubstr("format7_0 cannot be converted"));
}

TEST_F(IidcCameraTest, AnUnsupportedRateIsAnErrorListingTheSupportedOnes) {
  const std::string error = OpenError([](auto& o) { o.framerate = IidcFramerate::k60; });
  EXPECT_THAT(error, HasSubstr("60 frames/s is not supported"));
  EXPECT_THAT(error, HasSubstr("supported: 3.75, 7.5, 15, 30"));
}

TEST_F(IidcCameraTest, SpeedsAbove400NeedA1394bCamera) {
  IidcCameraOptions options;
  options.iso_speed_mbps = 800;
  EXPECT_THAT(OpenError([](auto& o) { o.iso_speed_mbps = 800; }), HasSubstr("S800 needs 1394b"));
  FakeIidcCameraSpec b_camera = DfwVl500();
  b_camera.b_mode = true;
  world_ = std::make_unique<FakeIidcWorld>(std::vector<FakeIidcCameraSpec>{b_camera});
  MakeCamera(options)->Open();
  EXPECT_TRUE(InOrder(world_->Calls(), {"operation_mode 1394b", "iso_speed 800"}));
}

TEST_F(IidcCameraTest, AppliesConfiguredFeatures) {
  IidcCameraOptions options;
  options.features = {
      {IidcFeature::kShutter, IidcControl::kManual, 400u, std::nullopt, std::nullopt, std::nullopt},
      {IidcFeature::kGain, IidcControl::kManual, std::nullopt, 6.0, std::nullopt, std::nullopt},
      {IidcFeature::kWhiteBalance, IidcControl::kManual, std::nullopt, std::nullopt, 80u, 90u},
      {IidcFeature::kZoom, IidcControl::kManual, 100u, std::nullopt, std::nullopt, std::nullopt},
      {IidcFeature::kFocus, IidcControl::kAuto, std::nullopt, std::nullopt, std::nullopt, std::nullopt},
      {IidcFeature::kIris, IidcControl::kOff, std::nullopt, std::nullopt, std::nullopt, std::nullopt},
      {IidcFeature::kWhiteBalance, IidcControl::kOnePush, std::nullopt, std::nullopt, std::nullopt,
       std::nullopt},
  };
  MakeCamera(options)->Open();
  const auto calls = world_->Calls();
  EXPECT_TRUE(InOrder(
      calls,
      {"framerate 30", "feature_mode shutter manual", "feature_value shutter 400", "feature_mode gain manual",
       "absolute_control gain on", "absolute_value gain 6", "feature_mode white_balance manual",
       "white_balance 80 90", "feature_mode zoom manual", "feature_value zoom 100", "feature_mode focus auto",
       "feature_power iris off", "feature_mode white_balance one_push", "capture_setup 4"}))
      << ::testing::PrintToString(calls);
  EXPECT_FALSE(world_->Called("absolute_control shutter off"));  // shutter has no absolute control
}

TEST_F(IidcCameraTest, FeatureRequestsTheCameraCannotMeetAreErrorsBeforeAnythingIsApplied) {
  auto open_with = [&](IidcFeatureSetting setting) {
    return OpenError([&](IidcCameraOptions& o) { o.features = {setting}; });
  };
  const std::string absent = open_with({IidcFeature::kPan, IidcControl::kAuto, {}, {}, {}, {}});
  EXPECT_THAT(absent, HasSubstr("feature pan is not available on DFW-VL500 2.30"));
  EXPECT_THAT(absent, HasSubstr("available: brightness, white_balance, shutter, gain, iris, focus, zoom"));
  EXPECT_THAT(open_with({IidcFeature::kZoom, IidcControl::kManual, 5000u, {}, {}, {}}),
              HasSubstr("zoom value 5000 is outside the camera's range [40, 1432]"));
  EXPECT_THAT(open_with({IidcFeature::kZoom, IidcControl::kAuto, {}, {}, {}, {}}),
              HasSubstr("zoom has no auto mode; modes: manual"));
  EXPECT_THAT(open_with({IidcFeature::kBrightness, IidcControl::kOff, {}, {}, {}, {}}),
              HasSubstr("brightness cannot be switched off"));
  EXPECT_THAT(open_with({IidcFeature::kShutter, IidcControl::kManual, {}, 0.01, {}, {}}),
              HasSubstr("shutter has no absolute control"));
  EXPECT_THAT(open_with({IidcFeature::kGain, IidcControl::kManual, {}, 30.0, {}, {}}),
              HasSubstr("gain absolute 30 is outside the camera's range [0, 18]"));
  EXPECT_THAT(open_with({IidcFeature::kWhiteBalance, IidcControl::kManual, {}, {}, 80u, 300u}),
              HasSubstr("white_balance rv 300 is outside"));
  EXPECT_EQ(world_->CountCalls("feature_mode") + world_->CountCalls("feature_value") +
                world_->CountCalls("feature_power"),
            0);
  EXPECT_EQ(world_->CountCalls("video_mode"), 0);
}

TEST_F(IidcCameraTest, GrabDrainsTheRingToTheNewestFrame) {
  std::unique_ptr<IidcCamera> camera;
  const auto frame = OpenDeliverGrab(camera, 3);
  ASSERT_TRUE(frame);
  EXPECT_EQ(frame->image.type(), CV_8UC3);
  EXPECT_EQ(frame->image.size(), cv::Size(640, 480));
  // Y with U = V = 128 in full range is gray Y.
  EXPECT_EQ(frame->image.at<cv::Vec3b>(10, 10), cv::Vec3b::all(FakeFrameLuma(2)));
  EXPECT_EQ(frame->sequence, 3u);
  EXPECT_EQ(camera->FramesDrained(), 2u);
  EXPECT_EQ(world_->LentFrames(), 0);
  EXPECT_EQ(world_->QueuedFrames(), 0);
}

TEST_F(IidcCameraTest, TimestampsComeFromTheDriver) {
  IidcCameraOptions options;
  options.timestamp_offset = Seconds(-0.01);
  auto camera = MakeCamera(options);
  camera->Open();
  world_->clock()->SleepFor(Seconds(0.2));
  const Seconds landed = Now();
  world_->Deliver(1);
  world_->clock()->SleepFor(Seconds(0.05));  // the frame waits in the ring for 50 ms
  const auto frame = camera->Grab(Seconds(0.5));
  ASSERT_TRUE(frame);
  EXPECT_NEAR(frame->timestamp.count(), landed.count() - 0.01, 1e-6);
}

TEST_F(IidcCameraTest, TimesOutWithoutAFrameByPolling) {
  auto camera = MakeCamera();
  camera->Open();
  const Seconds start = Now();
  EXPECT_FALSE(camera->Grab(Seconds(0.3)));
  EXPECT_NEAR((Now() - start).count(), 0.3, 0.01);
  EXPECT_TRUE(camera->Health().connected);
  EXPECT_GE(world_->CountCalls("enumerate"), 1);
}

TEST_F(IidcCameraTest, SequenceCountsFramesTheFullRingDropped) {
  auto camera = MakeCamera();
  camera->Open();
  world_->Deliver(1);
  ASSERT_EQ(camera->Grab(Seconds(0.5))->sequence, 1u);
  // Nobody grabs for a second: the 4-buffer ring keeps the 4 oldest of 10 frames.
  world_->clock()->SleepFor(Seconds(1.0));
  world_->Deliver(10);
  const auto frame = camera->Grab(Seconds(0.5));
  ASSERT_TRUE(frame);
  // The newest frame in the ring landed at 1.0 - 6/30 s = 24 periods after the first.
  EXPECT_EQ(frame->sequence, 25u);
  EXPECT_EQ(Luma(*frame), FakeFrameLuma(4));
}

TEST_F(IidcCameraTest, AStalledCameraIsReportedThenReopenedAtOneHertz) {
  auto camera = MakeCamera();
  camera->Open();
  world_->Deliver(1);
  ASSERT_TRUE(camera->Grab(Seconds(0.5)));
  EXPECT_FALSE(camera->Grab(Seconds(1.0)));
  EXPECT_FALSE(camera->Grab(Seconds(0.9)));
  EXPECT_THAT(ErrorOf([&] { camera->Grab(Seconds(1.0)); }), HasSubstr("no frame for"));
  DeviceHealth health = camera->Health();
  EXPECT_FALSE(health.connected);
  EXPECT_EQ(health.errors, 1u);
  EXPECT_THAT(health.last_error, HasSubstr("no frame for"));
  EXPECT_TRUE(
      InOrder(world_->Calls(), {"transmission off", "capture_stop", "iso_release_all", "camera_free"}));
  const int enumerations = world_->CountCalls("enumerate");
  // Within the second after the failure, Grab waits and does not touch the bus.
  EXPECT_FALSE(camera->Grab(Seconds(0.5)));
  EXPECT_EQ(world_->CountCalls("enumerate"), enumerations);
  world_->SetAutoRate(30);
  const auto frame = camera->Grab(Seconds(1.0));  // the attempt at 1 s succeeds; frames flow
  ASSERT_TRUE(frame);
  EXPECT_EQ(world_->CountCalls("enumerate"), enumerations + 1);
  health = camera->Health();
  EXPECT_TRUE(health.connected);
  EXPECT_EQ(health.reconnects, 1u);
  EXPECT_TRUE(health.last_error.empty());
  EXPECT_GT(frame->sequence, 1u);
}

TEST_F(IidcCameraTest, AnUnpluggedCameraIsRetriedOnceASecondUntilItReturns) {
  auto camera = MakeCamera();
  camera->Open();
  world_->Unplug();
  EXPECT_THAT(ErrorOf([&] { camera->Grab(Seconds(0.1)); }), HasSubstr("IOCTL"));
  const int enumerations = world_->CountCalls("enumerate");
  const Seconds start = Now();
  while (Now() - start < Seconds(3.5)) EXPECT_FALSE(camera->Grab(Seconds(0.25)));
  EXPECT_EQ(world_->CountCalls("enumerate") - enumerations, 3);  // at 1, 2 and 3 s
  EXPECT_FALSE(camera->Health().connected);
  EXPECT_THAT(camera->Health().last_error, HasSubstr("no IIDC camera"));
  EXPECT_EQ(camera->Health().errors, 1u);  // reported once, not once per retry
  world_->Replug();
  world_->SetAutoRate(30);
  std::optional<Frame> frame = fakes::GrabFirstFrame(*camera, 10);
  ASSERT_TRUE(frame);
  EXPECT_EQ(camera->Health().reconnects, 1u);
  EXPECT_TRUE(camera->Health().connected);
}

TEST_F(IidcCameraTest, OpenWithoutACameraFailsButGrabKeepsTrying) {
  world_->Unplug();
  auto camera = MakeCamera();
  EXPECT_THAT(ErrorOf([&] { camera->Open(); }), HasSubstr("no IIDC camera on the IEEE-1394 bus"));
  EXPECT_FALSE(camera->Health().connected);
  world_->Replug();
  world_->SetAutoRate(30);
  std::optional<Frame> frame = fakes::GrabFirstFrame(*camera, 10);
  ASSERT_TRUE(frame);
  EXPECT_EQ(camera->Health().reconnects, 0u);  // the first connection is not a reconnect
}

TEST_F(IidcCameraTest, ALibdc1394ThatCannotStartIsRetriedToo) {
  world_->FailBusCreation(true);
  auto camera = MakeCamera();
  EXPECT_THAT(ErrorOf([&] { camera->Open(); }), HasSubstr("dc1394_new failed"));
  world_->FailBusCreation(false);
  world_->SetAutoRate(30);
  std::optional<Frame> frame = fakes::GrabFirstFrame(*camera, 10);
  EXPECT_TRUE(frame);
}

TEST_F(IidcCameraTest, CaptureSetupFailureReleasesIsoResourcesAndRetries) {
  world_->FailNextCaptureSetups(1);
  auto camera = MakeCamera();
  camera->Open();
  EXPECT_TRUE(InOrder(world_->Calls(), {"capture_setup 4", "get_iso_channel", "get_bandwidth_usage",
                                        "iso_release_all", "iso_release_channel 3",
                                        "iso_release_bandwidth 1234", "capture_setup 4", "transmission on"}));
  EXPECT_FALSE(world_->Called("reset_bus"));
  EXPECT_TRUE(camera->Health().connected);
}

TEST_F(IidcCameraTest, ABusResetIsTheLastResort) {
  world_->FailNextCaptureSetups(2);
  auto camera = MakeCamera();
  const Seconds start = Now();
  camera->Open();
  EXPECT_TRUE(InOrder(world_->Calls(), {"capture_setup 4", "iso_release_all", "capture_setup 4", "reset_bus",
                                        "video_mode 640x480_yuv422", "capture_setup 4", "transmission on"}));
  EXPECT_GE((Now() - start).count(), 1.0);  // let the bus settle
  EXPECT_TRUE(camera->Health().connected);
}

TEST_F(IidcCameraTest, GivesUpAfterTheBusResetOrWhenBusResetsAreNotAllowed) {
  world_->FailNextCaptureSetups(3);
  EXPECT_THAT(ErrorOf([&] { MakeCamera()->Open(); }),
              HasSubstr("after releasing ISO resources and a bus reset"));
  world_ = std::make_unique<FakeIidcWorld>();
  world_->FailNextCaptureSetups(2);
  IidcCameraOptions options;
  options.allow_bus_reset = false;
  EXPECT_THAT(ErrorOf([&] { MakeCamera(options)->Open(); }), HasSubstr("allow_bus_reset is off"));
  EXPECT_FALSE(world_->Called("reset_bus"));
}

TEST_F(IidcCameraTest, CorruptFramesAreDroppedAndReturnedToTheRing) {
  auto camera = MakeCamera();
  camera->Open();
  world_->MarkNextFrameCorrupt();
  world_->Deliver(1);
  EXPECT_FALSE(camera->Grab(Seconds(0.2)));
  EXPECT_EQ(world_->LentFrames(), 0);
  world_->Deliver(1);
  EXPECT_TRUE(camera->Grab(Seconds(0.2)));
}

TEST_F(IidcCameraTest, AFrameOfTheWrongSizeIsADeviceError) {
  auto camera = MakeCamera();
  camera->Open();
  world_->SetWrongFrameSize(true);
  world_->Deliver(1);
  EXPECT_THAT(ErrorOf([&] { camera->Grab(Seconds(0.2)); }), HasSubstr("does not match the video mode"));
  EXPECT_EQ(world_->LentFrames(), 0);
  EXPECT_FALSE(camera->Health().connected);
}

TEST_F(IidcCameraTest, GrayOutputIsTheLumaPlane) {
  IidcCameraOptions options;
  options.color = OutputColor::kGray;
  options.video_mode = IidcVideoMode::k320x240Yuv422;
  std::unique_ptr<IidcCamera> camera;
  const auto frame = OpenDeliverGrab(camera, 1, options);
  ASSERT_TRUE(frame);
  EXPECT_EQ(frame->image.type(), CV_8UC1);
  EXPECT_EQ(frame->image.size(), cv::Size(320, 240));
  EXPECT_EQ(frame->image.at<uint8_t>(5, 5), FakeFrameLuma(0));
}

TEST_F(IidcCameraTest, FeaturesChangedAtRunTimeAreCheckedAndKeptForReconnects) {
  auto camera = MakeCamera();
  camera->Open();
  camera->SetFeature({IidcFeature::kZoom, IidcControl::kManual, 200u, {}, {}, {}});
  EXPECT_TRUE(world_->Called("feature_value zoom 200"));
  EXPECT_THAT(ErrorOf([&] {
                camera->SetFeature({IidcFeature::kZoom, IidcControl::kManual, 2000u, {}, {}, {}});
              }),
              HasSubstr("outside the camera's range"));
  EXPECT_FALSE(world_->Called("feature_value zoom 2000"));
  const auto features = camera->Features();
  EXPECT_TRUE(std::any_of(features.begin(), features.end(), [](const IidcFeatureInfo& f) {
    return f.id == IidcFeature::kZoom && f.max == 1432;
  }));
  world_->Unplug();
  EXPECT_THROW(camera->Grab(Seconds(0.1)), DriverError);
  world_->Replug();
  world_->SetAutoRate(30);
  std::optional<Frame> frame = fakes::GrabFirstFrame(*camera, 10);
  ASSERT_TRUE(frame);
  EXPECT_EQ(world_->CountCalls("feature_value zoom 200"), 2);
}

TEST_F(IidcCameraTest, StreamsWhileOtherThreadsReadStatus) {
  world_->SetAutoRate(30);
  auto camera = MakeCamera();
  camera->Open();
  const std::vector<uint64_t> sequences = fakes::GrabWhileReadingStatus(*camera, 20, [&] {
    (void)camera->Health();
    (void)camera->Info();
    (void)camera->Features();
    (void)camera->FramesDrained();
  });
  EXPECT_EQ(sequences, fakes::SequencesFromOne(20));  // one frame per period, nothing lost
}

}  // namespace iidc_camera_test
}  // namespace robotd::drivers
