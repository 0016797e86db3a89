#include "daemon/device_commands.h"

#include <thread>

#include <gtest/gtest.h>

#include "drivers/pattern/pattern_camera.h"

namespace robotd {
namespace device_commands_test {

using protocol::Json;

// The simulated PTU and base (drivers/sim) stand in for the hardware; the commands are real.
class DeviceCommandsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const std::string world = std::string(ROBOTD_SOURCE_DIR) + "/config/worlds/square_room.toml";
    doc_ = std::make_unique<ConfigDocument>(ConfigDocument::Parse(
        "[camera]\ndriver = \"pattern\"\n[ptu]\ndriver = \"sim\"\n[base]\ndriver = \"sim\"\n"
        "[sim]\nworld = \"" + world + "\"\ntime_scale = 5.0\n",
        "test.toml"));
    drivers_ = drivers::MakeDrivers(doc_->Root());
    drivers_.pan_tilt->Open();
    drivers_.base->Open();
    commands_ = std::make_unique<DeviceCommands>(drivers_, ownership_);
    commands_->Register(registry_);
  }
  void TearDown() override {
    drivers_.base->Close();
    drivers_.pan_tilt->Close();
  }
  Json Run(const std::string& cmd, Json args = Json::object()) {
    return Json::parse(registry_.Dispatch(CommandContext{1}, protocol::Request{1, cmd, std::move(args)}));
  }

  std::unique_ptr<ConfigDocument> doc_;
  drivers::DriverSet drivers_;
  DeviceOwnership ownership_;
  CommandRegistry registry_;
  std::unique_ptr<DeviceCommands> commands_;
};

TEST_F(DeviceCommandsTest, PtuMoveReachesTargetInDegrees) {
  Json status = Run("ptu.status");
  ASSERT_TRUE(status["ok"].get<bool>()) << status;
  EXPECT_TRUE(status["result"]["connected"].get<bool>());
  EXPECT_LT(status["result"]["limits"]["pan_min_deg"].get<double>(), -150);
  Json move = Run("ptu.move", {{"pan_deg", 30}, {"tilt_deg", -10}});
  ASSERT_TRUE(move["ok"].get<bool>()) << move;
  ASSERT_TRUE(drivers_.pan_tilt->AwaitCompletion(Seconds(10)));
  status = Run("ptu.status");
  EXPECT_NEAR(status["result"]["pan_deg"].get<double>(), 30, 0.1);
  EXPECT_NEAR(status["result"]["tilt_deg"].get<double>(), -10, 0.1);
}

TEST_F(DeviceCommandsTest, PtuMoveOutsideLimitsIsRefusedWithRange) {
  Json move = Run("ptu.move", {{"pan_deg", 400}});
  EXPECT_EQ(move["error"]["code"], protocol::kInvalidArgs);
  EXPECT_NE(move["error"]["message"].get<std::string>().find("outside"), std::string::npos);
}

TEST_F(DeviceCommandsTest, MovesAreRefusedWhileNavigatorOwnsDevicesButStopIsNot) {
  DeviceClaim ptu(ownership_, "ptu", "navigator (goal 4)");
  DeviceClaim base(ownership_, "base", "navigator (goal 4)");
  Json move = Run("ptu.move", {{"pan_deg", 10}});
  EXPECT_EQ(move["error"]["code"], protocol::kBusy);
  EXPECT_NE(move["error"]["message"].get<std::string>().find("navigator (goal 4)"), std::string::npos);
  EXPECT_EQ(Run("base.drive", {{"linear_mps", 0.2}})["error"]["code"], protocol::kBusy);
  EXPECT_TRUE(Run("base.stop")["ok"].get<bool>());
  EXPECT_EQ(Run("ptu.status")["result"]["owner"], "navigator (goal 4)");
}

TEST_F(DeviceCommandsTest, TimedDriveMovesTheBaseThenStops) {
  Json drive = Run("base.drive", {{"linear_mps", 0.3}, {"duration_s", 0.2}});
  ASSERT_TRUE(drive["ok"].get<bool>()) << drive;
  EXPECT_EQ(Run("base.drive", {{"linear_mps", 3.0}})["error"]["code"], protocol::kInvalidArgs);
  EXPECT_EQ(Run("base.drive", {{"duration_s", 60}})["error"]["code"], protocol::kInvalidArgs);
  // The wall-clock duration is 0.2 s; the simulation runs 5x faster, so the robot moves ~0.3 m.
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  commands_->Tick();
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  Json status = Run("base.status");
  ASSERT_TRUE(status["ok"].get<bool>()) << status;
  const double x = status["result"]["odometry"]["x_m"].get<double>();
  const double y = status["result"]["odometry"]["y_m"].get<double>();
  EXPECT_GT(std::hypot(x, y), 0.05);
  EXPECT_FALSE(status["result"]["manual_drive"].get<bool>());
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  EXPECT_NEAR(Run("base.status")["result"]["linear_mps"].get<double>(), 0.0, 1e-3);
}

TEST(DeviceCommandsWithoutDevices, SayWhatIsMissing) {
  drivers::DriverSet none;
  DeviceOwnership ownership;
  CommandRegistry registry;
  DeviceCommands commands(none, ownership);
  commands.Register(registry);
  Json reply = Json::parse(registry.Dispatch(CommandContext{1}, protocol::Request{1, "ptu.status", Json::object()}));
  EXPECT_EQ(reply["error"]["code"], protocol::kNotFound);
  EXPECT_NE(reply["error"]["message"].get<std::string>().find("no pan-tilt unit configured"), std::string::npos);
  reply = Json::parse(registry.Dispatch(CommandContext{1}, protocol::Request{1, "base.stop", Json::object()}));
  EXPECT_EQ(reply["error"]["code"], protocol::kNotFound);
}

TEST_F(DeviceCommandsTest, CameraFaultFlipsTheMockCamerasSwitch) {
  ASSERT_TRUE(drivers_.camera_faults);  // the pattern camera is a mock
  Json reply = Run("sim.camera_fault", {{"mode", "vanish"}});
  ASSERT_TRUE(reply["ok"].get<bool>()) << reply;
  EXPECT_EQ(reply["result"]["previous"], "none");
  EXPECT_EQ(drivers_.camera_faults->Get(), drivers::CameraFault::kVanish);
  reply = Run("sim.camera_fault", {{"mode", "unplugged"}});
  EXPECT_EQ(reply["error"]["code"], protocol::kInvalidArgs);
  EXPECT_NE(reply["error"]["message"].get<std::string>().find("none, stall, wrong_size, vanish"), std::string::npos);
  EXPECT_EQ(drivers_.camera_faults->Get(), drivers::CameraFault::kVanish);  // a refused mode changes nothing
  reply = Run("sim.camera_fault", {{"mode", "none"}});
  EXPECT_EQ(reply["result"]["previous"], "vanish");
  EXPECT_EQ(drivers_.camera_faults->Get(), drivers::CameraFault::kNone);
}

TEST(DeviceCommandsWithoutDevices, CameraFaultsNeedAMockCamera) {
  drivers::DriverSet real;  // a camera without a fault switch: what iidc and v4l2 are
  real.camera = std::make_unique<drivers::PatternCamera>(drivers::PatternCameraOptions{}, MakeSteadyClock());
  DeviceOwnership ownership;
  CommandRegistry registry;
  DeviceCommands commands(real, ownership);
  commands.Register(registry);
  const Json reply = Json::parse(
      registry.Dispatch(CommandContext{1}, protocol::Request{1, "sim.camera_fault", Json{{"mode", "stall"}}}));
  EXPECT_EQ(reply["error"]["code"], protocol::kNotAllowed);
  EXPECT_NE(reply["error"]["message"].get<std::string>().find("needs a mock camera"), std::string::npos) << reply;
}

TEST(DeviceOwnership, OneOwnerAtATime) {
  DeviceOwnership ownership;
  EXPECT_TRUE(ownership.TryAcquire("ptu", "a"));
  EXPECT_TRUE(ownership.TryAcquire("ptu", "a"));
  EXPECT_FALSE(ownership.TryAcquire("ptu", "b"));
  ownership.Release("ptu", "b");  // not the owner: no effect
  EXPECT_EQ(ownership.Owner("ptu"), "a");
  {
    DeviceClaim claim(ownership, "base", "c");
    EXPECT_TRUE(claim.held());
    DeviceClaim second(ownership, "base", "d");
    EXPECT_FALSE(second.held());
  }
  EXPECT_FALSE(ownership.Owner("base").has_value());
}

}  // namespace device_commands_test
}  // namespace robotd
