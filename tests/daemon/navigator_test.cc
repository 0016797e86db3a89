#include "daemon/navigator.h"

#include <gtest/gtest.h>

#include <atomic>
#include <thread>

#include "drivers/device_health.h"

namespace robotd {
namespace navigator_test {

// Collects the events of one goal until it ends.
std::vector<Event> EventsUntilEnd(EventHub& hub, double timeout_s = 5) {
  std::vector<Event> seen;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (std::chrono::steady_clock::now() < deadline) {
    for (Event& event : hub.Drain()) {
      seen.push_back(event);
      const std::string state = event.data["state"];
      if (state == "failed" || state == "succeeded" || state == "cancelled") return seen;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return seen;
}

void AwaitIdle(const Navigator& navigator) {
  for (int i = 0; i < 400 && navigator.Busy(); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(5));
}

// A task of `steps` steps of `step_s` each, counting what happened to it.
struct CountingTask : GoalTask {
  struct Counters {
    std::atomic<int> steps{0}, aborts{0};
  };
  CountingTask(Counters& counters, int steps, double step_s, std::vector<std::string> devices = {"ptu"})
      : counters_(counters), remaining_(steps), step_s_(step_s), devices_(std::move(devices)) {}
  std::vector<std::string> Devices() const override { return devices_; }
  bool Step(const GoalFeedback& feedback) override {
    std::this_thread::sleep_for(std::chrono::duration<double>(step_s_));
    ++counters_.steps;
    feedback({{"phase", "counting"}, {"left", remaining_}});
    return --remaining_ > 0;
  }
  void Abort() override { ++counters_.aborts; }
  nlohmann::json Result() const override { return {{"counted", counters_.steps.load()}}; }
  Counters& counters_;
  int remaining_;
  double step_s_;
  std::vector<std::string> devices_;
};

// A started navigator with its event hub and device claims; stopped at the end of the test (a
// second Stop() is a no-op).
class NavigatorTest : public ::testing::Test {
 protected:
  void SetUp() override { navigator.Start(); }
  void TearDown() override { navigator.Stop(); }

  EventHub hub;
  DeviceOwnership ownership;
  Navigator navigator{hub, ownership};
  CountingTask::Counters counters;
};

TEST_F(NavigatorTest, RunsATaskStepByStepAndReportsItsResult) {
  const uint64_t goal =
      navigator.Submit("panorama", "", 42, [&] { return std::make_unique<CountingTask>(counters, 5, 0.01); });
  std::vector<Event> events = EventsUntilEnd(hub);
  ASSERT_GE(events.size(), 7u);  // accepted, five steps, succeeded
  EXPECT_EQ(events.front().data["state"], "accepted");
  EXPECT_EQ(events[1].data["phase"], "counting");
  EXPECT_EQ(events.back().data["state"], "succeeded");
  EXPECT_EQ(events.back().data["result"]["counted"], 5);
  for (const Event& event : events) {
    EXPECT_EQ(event.stream, "nav");
    EXPECT_EQ(event.target_client, 42u);
    EXPECT_EQ(event.data["goal_id"], goal);
    EXPECT_EQ(event.data["kind"], "panorama");
  }
  EXPECT_EQ(counters.aborts, 0);
  AwaitIdle(navigator);
  EXPECT_EQ(navigator.Status()["last_goal"]["state"], "succeeded");
  EXPECT_THROW(navigator.Cancel(goal), GoalError);
  EXPECT_THROW(navigator.Cancel(999), GoalError);
}

TEST_F(NavigatorTest, CancelTakesEffectBetweenStepsAndAbortsTheMotion) {
  const uint64_t goal = navigator.Submit("goto", "kitchen", 1, [&] {
    return std::make_unique<CountingTask>(counters, 100000, 0.05, std::vector<std::string>{"ptu", "base"});
  });
  while (counters.steps < 3) std::this_thread::sleep_for(std::chrono::milliseconds(5));
  // The goal owns its devices: a second goal and manual moves are refused.
  EXPECT_THROW(
      navigator.Submit("panorama", "", 2, [&] { return std::make_unique<CountingTask>(counters, 1, 0); }),
      GoalError);
  EXPECT_TRUE(ownership.Owner("base").has_value());
  // A long goal keeps the heartbeat fresh (the systemd watchdog must not fire during a goal).
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  EXPECT_LT(navigator.heartbeat().SecondsSinceBeat(), 0.2);
  const auto cancelled_at = std::chrono::steady_clock::now();
  navigator.Cancel(goal);
  AwaitIdle(navigator);
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - cancelled_at).count(), 0.3);
  EXPECT_EQ(counters.aborts, 1);
  EXPECT_EQ(navigator.Status()["last_goal"]["state"], "cancelled");
  EXPECT_FALSE(ownership.Owner("base").has_value());
  EXPECT_FALSE(ownership.Owner("ptu").has_value());
}

struct FailingTask : GoalTask {
  explicit FailingTask(std::function<void()> fail, std::atomic<int>& aborts)
      : fail_(std::move(fail)), aborts_(aborts) {}
  std::vector<std::string> Devices() const override { return {"base"}; }
  bool Step(const GoalFeedback&) override {
    fail_();
    return true;
  }
  void Abort() override { ++aborts_; }
  std::function<void()> fail_;
  std::atomic<int>& aborts_;
};

TEST_F(NavigatorTest, FailuresEndTheGoalWithTheirCodeAndStopTheMotion) {
  std::atomic<int> aborts{0};
  const std::vector<std::pair<std::function<void()>, std::string>> cases = {
      {[] { throw GoalFailure("homing_failed", "step limit"); }, "homing_failed"},
      {[] { throw drivers::DriverError("base", "port vanished"); }, "device_error"},
      {[] { throw std::runtime_error("bug"); }, "internal"}};
  for (const auto& [fail, code] : cases) {
    navigator.Submit("goto", "lab", 1,
                     [&, fail = fail] { return std::make_unique<FailingTask>(fail, aborts); });
    std::vector<Event> events = EventsUntilEnd(hub);
    ASSERT_FALSE(events.empty());
    EXPECT_EQ(events.back().data["state"], "failed");
    EXPECT_EQ(events.back().data["error"]["code"], code);
    AwaitIdle(navigator);
  }
  EXPECT_EQ(aborts, 3);
  // A task that cannot even start (no map) fails without claiming anything.
  navigator.Submit("goto", "lab", 1,
                   []() -> std::unique_ptr<GoalTask> { throw GoalFailure("no_map", "none"); });
  std::vector<Event> events = EventsUntilEnd(hub);
  EXPECT_EQ(events.back().data["error"]["code"], "no_map");
}

TEST_F(NavigatorTest, StopCancelsARunningGoalPromptly) {
  navigator.Submit("panorama", "", 1, [&] { return std::make_unique<CountingTask>(counters, 100000, 0.05); });
  while (counters.steps < 1) std::this_thread::sleep_for(std::chrono::milliseconds(5));
  const auto start = std::chrono::steady_clock::now();
  navigator.Stop();
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 0.5);
  EXPECT_EQ(counters.aborts, 1);
}

}  // namespace navigator_test
}  // namespace robotd
