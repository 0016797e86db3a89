#include "daemon/navigator.h"

#include <gtest/gtest.h>

#include <fstream>
#include <thread>

#include "support/temp_dir.h"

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

TEST(Navigator, GoalWithoutMapFailsWithNoMap) {
  test_support::TempDir dir;
  EventHub hub;
  DeviceOwnership ownership;
  Navigator navigator(NavigatorOptions{dir / "map.rbtmap"}, hub, ownership);
  navigator.Start();
  const uint64_t goal = navigator.Submit("kitchen", 42);
  std::vector<Event> events = EventsUntilEnd(hub);
  ASSERT_GE(events.size(), 2u);
  EXPECT_EQ(events.front().data["state"], "accepted");
  EXPECT_EQ(events.back().data["state"], "failed");
  EXPECT_EQ(events.back().data["error"]["code"], "no_map");
  for (const Event& event : events) {
    EXPECT_EQ(event.stream, "nav");
    EXPECT_EQ(event.target_client, 42u);
    EXPECT_EQ(event.data["goal_id"], goal);
    EXPECT_EQ(event.data["node"], "kitchen");
  }
  // Let the loop record the ended goal, then it can be asked about.
  for (int i = 0; i < 200 && !navigator.Status().contains("last_goal"); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  EXPECT_EQ(navigator.Status()["last_goal"]["state"], "failed");
  EXPECT_THROW(navigator.Cancel(goal), GoalError);
  EXPECT_THROW(navigator.Cancel(999), GoalError);
  const uint64_t second = navigator.Submit("lab", 1);
  EXPECT_EQ(second, goal + 1);
  navigator.Stop();
}

TEST(Navigator, UnloadableMapIsReportedNotCrashed) {
  test_support::TempDir dir;
  std::ofstream(dir / "map.rbtmap") << "garbage";
  EventHub hub;
  DeviceOwnership ownership;
  Navigator navigator(NavigatorOptions{dir / "map.rbtmap"}, hub, ownership);
  navigator.Start();
  navigator.Submit("kitchen", 1);
  std::vector<Event> events = EventsUntilEnd(hub);
  ASSERT_FALSE(events.empty());
  EXPECT_EQ(events.back().data["state"], "failed");
  navigator.Stop();
}

TEST(Navigator, StopIsPromptWhileIdle) {
  EventHub hub;
  DeviceOwnership ownership;
  Navigator navigator(NavigatorOptions{"/nonexistent/map"}, hub, ownership);
  navigator.Start();
  const auto start = std::chrono::steady_clock::now();
  navigator.Stop();
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 0.5);
}

}  // namespace navigator_test
}  // namespace robotd
