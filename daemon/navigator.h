#pragma once
// The goal loop behind `goto <node>`, shaped like a ROS action: a goal is accepted with an id,
// reports feedback events on the "nav" stream, and ends succeeded / failed / cancelled. One goal
// at a time. Until the navigation layer (topological map, localization, homing) exists, a goal
// fails with "no_map" after checking the data directory for a map.
#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <filesystem>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include "daemon/device_ownership.h"
#include "daemon/event_hub.h"
#include "daemon/heartbeat.h"

namespace robotd {

struct NavigatorOptions {
  std::filesystem::path map_path;  // the topological map in the data directory
};

enum class GoalState { kAccepted, kActive, kSucceeded, kFailed, kCancelled };
const char* ToString(GoalState state);

struct GoalRecord {
  uint64_t id = 0;
  std::string node;
  uint64_t client_id = 0;  // the client that sent it gets every event of the goal
  GoalState state = GoalState::kAccepted;
  std::string error_code;
  std::string message;
};

class Navigator {
 public:
  Navigator(NavigatorOptions options, EventHub& events, DeviceOwnership& ownership);
  ~Navigator();
  void Start();
  void Stop();
  // Accepts a goal and returns its id; throws protocol::CommandError(kBusy) while one is active.
  uint64_t Submit(const std::string& node, uint64_t client_id);
  // Requests cancellation; throws protocol::CommandError(kNotFound) for an unknown or ended goal.
  void Cancel(uint64_t goal_id);
  nlohmann::json Status() const;
  const Heartbeat& heartbeat() const { return heartbeat_; }

 private:
  void Loop();
  void Run(GoalRecord& goal);
  void Publish(const GoalRecord& goal, nlohmann::json extra = nlohmann::json::object());
  void Finish(GoalRecord& goal, GoalState state, std::string code, std::string message);

  NavigatorOptions options_;
  EventHub& events_;
  DeviceOwnership& ownership_;
  mutable std::mutex mutex_;
  std::condition_variable wake_;
  std::optional<GoalRecord> pending_;
  std::optional<GoalRecord> active_;
  std::optional<GoalRecord> last_;
  uint64_t next_goal_id_ = 1;
  bool cancel_requested_ = false;
  bool stop_ = false;
  Heartbeat heartbeat_{"navigator"};
  std::thread thread_;
};

}  // namespace robotd
