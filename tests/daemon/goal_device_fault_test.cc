// A goal in progress whose base faults: the navigator ends it as failed with `device_error`, the
// driver's name and its error, aborts the task's motion (Stop on the base) and never hangs; the
// robot, once reachable again, never resumes the goal's old setpoint. The base is the real P2OS
// driver on the byte-level Pioneer simulator over a pseudo-terminal; the goal's task drives it the
// way GotoTask's motion phase does (a SetVelocity every 50 ms, daemon/goto_task.cc StepMotion;
// Stop in Abort, GotoTask::Abort), since a full goto needs a map of panoramas (tests/integration).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <atomic>
#include <thread>

#include "daemon/navigator.h"
#include "drivers/p2os/p2os_base.h"
#include "drivers/p2os/p2os_simulator.h"
#include "support/wait_until.h"
#include "tests/drivers/support/p2os_test_options.h"
#include "tests/drivers/support/serial_test_support.h"

namespace robotd {
namespace goal_device_fault_test {

using ::robotd::test_support::SecondsSince;
using ::robotd::test_support::WaitUntil;

// Drives the base forward until told otherwise; GotoTask's motion phase in miniature.
struct DrivingTask : GoalTask {
  DrivingTask(drivers::Base& base, std::atomic<int>& aborts) : base_(base), aborts_(aborts) {}
  std::vector<std::string> Devices() const override { return {"base"}; }
  bool Step(const GoalFeedback&) override {
    (void)base_.State();
    base_.SetVelocity(0.2, 0);  // throws DriverError when the base cannot drive
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    return true;  // never done by itself
  }
  void Abort() override {
    ++aborts_;
    try {
      base_.Stop();
    } catch (const std::exception&) {
      // GotoTask::Abort logs and goes on
    }
  }
  drivers::Base& base_;
  std::atomic<int>& aborts_;
};

class GoalDeviceFault : public ::testing::Test {
 protected:
  void SetUp() override {
    drivers::p2os::P2osSimulatorOptions sim;
    sim.link_path = drivers::fakes::UniqueLinkPath("goal_p2os");
    sim.robot.watchdog = Seconds(0.5);
    sim.robot.acceleration_mm_s2 = 2000;
    sim_ = std::make_unique<drivers::p2os::P2osSimulator>(sim, MakeSteadyClock());
    const drivers::P2osOptions options = drivers::fakes::FastP2osDriver(sim.link_path);
    base_ = std::make_unique<drivers::P2osBase>(options, MakeSteadyClock());
    base_->Open();
    ASSERT_TRUE(WaitUntil([&] { return base_->Health().connected; }, 3)) << base_->Health().last_error;
    navigator_.Start();
  }
  void TearDown() override {
    navigator_.Stop();
    base_.reset();
    sim_.reset();
  }

  // Starts the driving goal and waits until the robot moves.
  uint64_t DriveGoal() {
    const uint64_t goal = navigator_.Submit(
        "goto", "somewhere", 7, [this] { return std::make_unique<DrivingTask>(*base_, aborts_); });
    EXPECT_TRUE(WaitUntil([&] { return sim_->VelocityMmPerS() > 190; }, 2));
    return goal;
  }

  // The end event of the goal, waiting up to `timeout_s`.
  nlohmann::json EndEvent(double timeout_s) {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    while (std::chrono::steady_clock::now() < deadline) {
      for (Event& event : hub_.Drain()) {
        const std::string state = event.data["state"];
        if (state == "failed" || state == "succeeded" || state == "cancelled") return event.data;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    return {};
  }

  EventHub hub_;
  DeviceOwnership ownership_;
  Navigator navigator_{hub_, ownership_};
  std::unique_ptr<drivers::p2os::P2osSimulator> sim_;
  std::unique_ptr<drivers::P2osBase> base_;
  std::atomic<int> aborts_{0};
};

TEST_F(GoalDeviceFault, BaseUnpluggedMidGoalFailsItWithTheDeviceErrorAndTheRobotStaysStopped) {
  DriveGoal();
  const auto fault = std::chrono::steady_clock::now();
  sim_->Unplug();
  const nlohmann::json end = EndEvent(2);
  ASSERT_FALSE(end.is_null()) << "the goal did not end";
  EXPECT_LT(SecondsSince(fault), 1.0);
  EXPECT_EQ(end["state"], "failed");
  EXPECT_EQ(end["error"]["code"], "device_error");
  // Whichever comes first, the link thread's hang-up ("not connected (...hung up...)", however
  // many reconnect attempts failed since) or our own failed write, says so.
  EXPECT_THAT(end["error"]["message"].get<std::string>(),
              ::testing::AllOf(
                  ::testing::HasSubstr("p2os: cannot drive"),
                  ::testing::AnyOf(::testing::HasSubstr("hung up"), ::testing::HasSubstr("write failed"))));
  EXPECT_EQ(aborts_, 1);
  EXPECT_FALSE(navigator_.Busy());
  EXPECT_FALSE(ownership_.Owner("base").has_value());
  // Out of reach, the robot stops on its watchdog; plugged in again, it is not revived.
  ASSERT_TRUE(WaitUntil([&] { return sim_->WatchdogTripped() && sim_->VelocityMmPerS() == 0; }, 2));
  sim_->Plug();
  ASSERT_TRUE(WaitUntil([&] { return base_->Health().connected; }, 3)) << base_->Health().last_error;
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  EXPECT_EQ(sim_->VelocityMmPerS(), 0);
  for (const auto& wake : sim_->WatchdogWakes()) EXPECT_FALSE(wake.resumed) << int(wake.command);
}

TEST_F(GoalDeviceFault, SilentBaseMidGoalFailsItAndTheRobotIsStopped) {
  DriveGoal();
  const auto fault = std::chrono::steady_clock::now();
  sim_->SetSilent(true);  // no SIPs: the driver drops the link after sip_timeout (0.4 s)
  const nlohmann::json end = EndEvent(2);
  ASSERT_FALSE(end.is_null()) << "the goal did not end";
  EXPECT_LT(SecondsSince(fault), 1.5);
  EXPECT_EQ(end["error"]["code"], "device_error");
  EXPECT_THAT(end["error"]["message"].get<std::string>(),
              ::testing::AllOf(::testing::HasSubstr("p2os"), ::testing::HasSubstr("no SIP")));
  EXPECT_EQ(aborts_, 1);
  // The robot still hears: the reconnect attempts' zero motion stops it.
  ASSERT_TRUE(WaitUntil([&] { return sim_->VelocityMmPerS() == 0; }, 2));
  EXPECT_EQ(sim_->SetpointMmPerS(), 0);
}

}  // namespace goal_device_fault_test
}  // namespace robotd
