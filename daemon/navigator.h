#pragma once
// The goal loop behind `goto <node>`, `panorama` and `map.add_node`, shaped like a ROS action: a
// goal is accepted with an id, reports feedback events on the "nav" stream (to the client that
// sent it), and ends succeeded / failed / cancelled. One goal at a time: the goal owns the devices
// its task moves, so a second goal, or a manual move of those devices, is refused with `busy`.
// The work itself is a GoalTask run as short steps (daemon/goal_task.h): between steps the loop
// beats its heartbeat and honours a cancel request, which stops the task's motion at once.
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>

#include "core/loop_thread.h"
#include "daemon/device_ownership.h"
#include "daemon/event_hub.h"
#include "daemon/goal_task.h"

namespace robotd {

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
  std::string kind;        // "goto", "panorama", "map.add_node"
  std::string node;        // the goal's node (destination of goto, name of map.add_node), may be empty
  uint64_t client_id = 0;  // the client that sent it gets every event of the goal
  GoalState state = GoalState::kAccepted;
  std::string error_code;
  std::string message;
  nlohmann::json result;   // of a succeeded goal
};

// Builds the goal's task on the navigator's thread when the goal starts (so a task that loads a
// map or plans a sweep does that off the server's thread). May throw GoalFailure.
using GoalTaskFactory = std::function<std::unique_ptr<GoalTask>()>;

class Navigator {
 public:
  Navigator(EventHub& events, DeviceOwnership& ownership);
  ~Navigator();
  void Start();
  // Cancels a running goal (its motion stops), then ends the thread.
  void Stop();
  // Accepts a goal and returns its id; throws GoalError(kBusy) while one is pending or active.
  uint64_t Submit(std::string kind, std::string node, uint64_t client_id, GoalTaskFactory factory);
  // Requests cancellation; throws GoalError(kNotFound) for an unknown or ended goal.
  void Cancel(uint64_t goal_id);
  // True while a goal is pending or running.
  bool Busy() const;
  nlohmann::json Status() const;
  const Heartbeat& heartbeat() const { return loop_.heartbeat(); }

 private:
  void Step();  // waits for a goal and runs it
  void Run(GoalRecord& goal, const GoalTaskFactory& factory);
  bool CancelRequested() const;
  void Publish(const GoalRecord& goal, nlohmann::json extra = nlohmann::json::object());
  // Records how the goal ended; PublishEnd tells the client once the goal is no longer active.
  void Finish(GoalRecord& goal, GoalState state, std::string code, std::string message);
  void PublishEnd(const GoalRecord& goal);

  EventHub& events_;
  DeviceOwnership& ownership_;
  mutable std::mutex mutex_;
  std::optional<GoalRecord> pending_;
  GoalTaskFactory pending_factory_;
  std::optional<GoalRecord> active_;
  std::optional<GoalRecord> last_;
  uint64_t next_goal_id_ = 1;
  bool cancel_requested_ = false;
  LoopThread loop_{"navigator"};
};

}  // namespace robotd
