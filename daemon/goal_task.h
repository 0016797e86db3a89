#pragma once
// One long job of the navigator (`goto`, `panorama`, `map.add_node`), run as short steps on the
// navigator's thread: between two steps the navigator checks for a cancel request (effective
// within 0.3 s, DESIGN.md "Threads and timing") and beats its heartbeat, so a goal of minutes
// never starves the systemd watchdog. The algorithms a task calls live in navigation/; a task is
// the daemon's glue between them, the devices and the goal's events.
#include <functional>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/coded_error.h"

namespace robotd {

// A goal ends in failure with a machine-readable reason (`no_map`, `device_error`, ...).
class GoalFailure : public CodedError {
 public:
  using CodedError::CodedError;
};

// Publishes a feedback event of the running goal (merged into the goal's "nav" event).
using GoalFeedback = std::function<void(nlohmann::json)>;

class GoalTask {
 public:
  virtual ~GoalTask() = default;
  // The devices the task moves ("ptu", "base"): claimed for the goal's lifetime, so manual
  // commands are refused with `busy` meanwhile.
  virtual std::vector<std::string> Devices() const = 0;
  // One bounded piece of work (at most about 0.1 s of waiting); false once the task is complete.
  // Throws GoalFailure (or anything else: reported as `internal`).
  virtual bool Step(const GoalFeedback& feedback) = 0;
  // Cancelled, failed or shut down: stop every motion at once. Must not throw.
  virtual void Abort() = 0;
  // What the final "succeeded" event carries.
  virtual nlohmann::json Result() const { return nlohmann::json::object(); }
};

}  // namespace robotd
