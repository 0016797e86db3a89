#include "drivers/odometry_heading.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <mutex>
#include <numbers>

#include "drivers/driver_set.h"
#include "support/angles.h"
#include "support/error_of.h"

namespace robotd::drivers {
namespace odometry_heading_test {
using ::robotd::test_support::kDeg;

// A base whose state and health the test sets.
class ScriptedBase final : public Base {
 public:
  ScriptedBase() : Base("scripted") {}
  void Open() override {}
  void Close() override {}
  void SetVelocity(double, double) override {}
  void Stop() override {}
  BaseState State() override {
    std::lock_guard lock(mutex_);
    return state;
  }
  DeviceHealth Health() const override {
    std::lock_guard lock(mutex_);
    return health;
  }
  mutable std::mutex mutex_;
  BaseState state;
  DeviceHealth health;
};

TEST(OdometryHeading, YawIsOdometryPlusOffsetWrapped) {
  auto clock = MakeSteadyClock();
  ScriptedBase base;
  base.health.connected = true;
  base.state.odometry.theta_rad = 170 * kDeg;
  base.state.timestamp = clock->Now() + Seconds(1e-6);
  OdometryHeading heading(&base, OdometryHeadingOptions{30 * kDeg, Seconds(1)}, clock);
  EXPECT_FALSE(heading.YawRad().has_value());  // not opened
  heading.Open();
  const auto yaw = heading.YawRad();
  ASSERT_TRUE(yaw.has_value());
  EXPECT_NEAR(*yaw, -160 * kDeg, 1e-12);
  EXPECT_EQ(heading.Kind(), "odometry");
  EXPECT_TRUE(heading.Health().connected);
}

TEST(OdometryHeading, NoReadingWhenTheBaseIsDownOrStale) {
  auto clock = MakeSteadyClock();
  ScriptedBase base;
  OdometryHeading heading(&base, OdometryHeadingOptions{0, Seconds(0.05)}, clock);
  heading.Open();
  base.health.connected = true;
  EXPECT_FALSE(heading.YawRad().has_value());  // no SIP ever
  base.state.timestamp = clock->Now();
  EXPECT_TRUE(heading.YawRad().has_value());
  clock->SleepFor(Seconds(0.08));
  EXPECT_FALSE(heading.YawRad().has_value());  // older than max_age
  base.state.timestamp = clock->Now();
  base.health.connected = false;
  base.health.last_error = "p2os: no SIP for 1.00 s";
  EXPECT_FALSE(heading.YawRad().has_value());
  EXPECT_FALSE(heading.Health().connected);
  EXPECT_EQ(heading.Health().last_error, "base: p2os: no SIP for 1.00 s");
}

TEST(OdometryHeading, FactoryBuildsTheSerialDriversAndChecksTheBase) {
  auto doc = ConfigDocument::Parse(
      "[ptu]\ndriver = \"ptu46\"\nport = \"/dev/ttyUSB0\"\n"
      "[base]\ndriver = \"p2os\"\nport = \"/dev/ttyS0\"\n"
      "[heading]\ndriver = \"odometry\"\nyaw_offset_deg = 90\n",
      "hw.toml");
  DriverSet set = MakeDrivers(doc.Root());  // constructs only: no device is touched
  ASSERT_NE(set.pan_tilt, nullptr);
  EXPECT_EQ(set.pan_tilt->Kind(), "ptu46");
  ASSERT_NE(set.base, nullptr);
  EXPECT_EQ(set.base->Kind(), "p2os");
  ASSERT_NE(set.heading, nullptr);
  EXPECT_EQ(set.heading->Kind(), "odometry");
  EXPECT_FALSE(set.heading->YawRad().has_value());

  auto no_base = ConfigDocument::Parse("[heading]\ndriver = \"odometry\"\n", "hw.toml");
  EXPECT_THAT(::robotd::test_support::ErrorOf<ConfigError>([&] { MakeDrivers(no_base.Root()); }),
              ::testing::HasSubstr("heading.driver"));
}

}  // namespace odometry_heading_test
}  // namespace robotd::drivers
