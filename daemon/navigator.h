#pragma once
// The goal loop behind `goto <node>`, shaped like a ROS action: a goal is accepted with an id,
// reports feedback events on the "nav" stream, and ends succeeded / failed / cancelled. One goal
// at a time. Until the navigation layer (topological map, localization, homing) exists, a goal
// fails with "no_map" after checking the data directory for a map.
#include <cstdint>
#include <deque>
#include <filesystem>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>

#include "core/loop_thread.h"
#include "daemon/device_ownership.h"
#include "daemon/event_hub.h"

namespace robotd {

struct NavigatorOptions {
  std::filesystem::path map_path;  // the topological map in the data directory

  // Throws std::invalid_argument naming the field (core/options_check.h).
  void Check() const;
};

// Why Submit or Cancel refused; the command handlers turn it into the protocol's error codes.
class GoalError : public std::runtime_error {
 public:
  enum class Reason { kBusy, kNotFound };
  GoalError(Reason reason, const std::string& message) : std::runtime_error(message), reason_(reason) {}
  Reason reason() const { return reason_; }

 private:
  Reason reason_;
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
  // Accepts a goal and returns its id; throws GoalError(kBusy) while one is active.
  uint64_t Submit(const std::string& node, uint64_t client_id);
  // Requests cancellation; throws GoalError(kNotFound) for an unknown or ended goal.
  void Cancel(uint64_t goal_id);
  nlohmann::json Status() const;
  const Heartbeat& heartbeat() const { return loop_.heartbeat(); }

 private:
  void Step();  // waits for a goal and runs it
  void Run(GoalRecord& goal);
  void Publish(const GoalRecord& goal, nlohmann::json extra = nlohmann::json::object());
  void Finish(GoalRecord& goal, GoalState state, std::string code, std::string message);

  NavigatorOptions options_;
  EventHub& events_;
  DeviceOwnership& ownership_;
  mutable std::mutex mutex_;
  std::optional<GoalRecord> pending_;
  std::optional<GoalRecord> active_;
  std::optional<GoalRecord> last_;
  uint64_t next_goal_id_ = 1;
  bool cancel_requested_ = false;
  LoopThread loop_{"navigator"};
};

}  // namespace robotd
