#include "daemon/navigator.h"

#include <vector>

#include "core/logging.h"
#include "daemon/protocol.h"
#include "drivers/device_health.h"

namespace robotd {

const char* ToString(GoalState state) {
  switch (state) {
    case GoalState::kAccepted: return "accepted";
    case GoalState::kActive: return "active";
    case GoalState::kSucceeded: return "succeeded";
    case GoalState::kFailed: return "failed";
    case GoalState::kCancelled: return "cancelled";
  }
  return "?";
}

namespace {
nlohmann::json ToJson(const GoalRecord& goal) {
  nlohmann::json json{{"goal_id", goal.id}, {"kind", goal.kind}, {"state", ToString(goal.state)}};
  if (!goal.node.empty()) json["node"] = goal.node;
  if (!goal.error_code.empty()) json["error"] = {{"code", goal.error_code}, {"message", goal.message}};
  return json;
}
}  // namespace

Navigator::Navigator(EventHub& events, DeviceOwnership& ownership) : events_(events), ownership_(ownership) {}

Navigator::~Navigator() { Stop(); }

void Navigator::Start() {
  {
    std::lock_guard lock(mutex_);
    cancel_requested_ = false;
  }
  loop_.Start([this] { Step(); });
}

void Navigator::Stop() {
  {
    std::lock_guard lock(mutex_);
    cancel_requested_ = true;
  }
  loop_.Stop();
}

uint64_t Navigator::Submit(std::string kind, std::string node, uint64_t client_id, GoalTaskFactory factory) {
  std::lock_guard lock(mutex_);
  if (active_ || pending_) {
    const GoalRecord& busy = active_ ? *active_ : *pending_;
    throw GoalError(GoalError::Reason::kBusy, "goal " + std::to_string(busy.id) + " (" + busy.kind +
                                                  ") is still running; cancel it first");
  }
  GoalRecord goal;
  goal.id = next_goal_id_++;
  goal.kind = std::move(kind);
  goal.node = std::move(node);
  goal.client_id = client_id;
  pending_ = goal;
  pending_factory_ = std::move(factory);
  cancel_requested_ = false;
  loop_.Wake();
  return goal.id;
}

void Navigator::Cancel(uint64_t goal_id) {
  std::lock_guard lock(mutex_);
  const bool known = (active_ && active_->id == goal_id) || (pending_ && pending_->id == goal_id);
  if (!known) {
    if (last_ && last_->id == goal_id) {
      throw GoalError(GoalError::Reason::kNotFound,
                      "goal " + std::to_string(goal_id) + " already ended (" + ToString(last_->state) + ")");
    }
    throw GoalError(GoalError::Reason::kNotFound, "no goal " + std::to_string(goal_id));
  }
  cancel_requested_ = true;
  loop_.Wake();
}

bool Navigator::Busy() const {
  std::lock_guard lock(mutex_);
  return active_.has_value() || pending_.has_value();
}

bool Navigator::CancelRequested() const {
  std::lock_guard lock(mutex_);
  return cancel_requested_;
}

nlohmann::json Navigator::Status() const {
  std::lock_guard lock(mutex_);
  nlohmann::json status{{"state", active_ || pending_ ? "busy" : "idle"}};
  if (active_) status["goal"] = ToJson(*active_);
  if (pending_) status["goal"] = ToJson(*pending_);
  if (last_) status["last_goal"] = ToJson(*last_);
  return status;
}

void Navigator::Publish(const GoalRecord& goal, nlohmann::json extra) {
  nlohmann::json data = ToJson(goal);
  data.update(extra);
  events_.Publish(protocol::kNavStream, std::move(data), goal.client_id);
}

void Navigator::Finish(GoalRecord& goal, GoalState state, std::string code, std::string message) {
  goal.state = state;
  goal.error_code = std::move(code);
  goal.message = std::move(message);
}

void Navigator::PublishEnd(const GoalRecord& goal) {
  const GoalState state = goal.state;
  nlohmann::json extra = nlohmann::json::object();
  if (state == GoalState::kSucceeded) extra["result"] = goal.result;
  if (state == GoalState::kCancelled && !goal.message.empty()) extra["message"] = goal.message;
  Publish(goal, std::move(extra));
  Logger("navigator")->info("goal {} ({}{}) {}{}", goal.id, goal.kind, goal.node.empty() ? "" : " " + goal.node,
                            ToString(state), goal.message.empty() ? "" : ": " + goal.message);
}

void Navigator::Step() {
  GoalRecord goal;
  GoalTaskFactory factory;
  {
    std::lock_guard lock(mutex_);
    if (pending_) {
      active_ = std::move(pending_);
      pending_.reset();
      goal = *active_;
      factory = std::move(pending_factory_);
      pending_factory_ = nullptr;
    }
  }
  if (goal.id == 0) {
    // Submit() wakes the loop; the timeout only bounds how stale the heartbeat gets.
    loop_.WaitFor(std::chrono::milliseconds(250));
    return;
  }
  Run(goal, factory);  // returns with the task gone and its device claims released
  {
    std::lock_guard lock(mutex_);
    last_ = goal;
    active_.reset();
  }
  // Only now does the client hear the end: a command it sends on that event finds the navigator
  // idle and the devices free.
  PublishEnd(goal);
}

void Navigator::Run(GoalRecord& goal, const GoalTaskFactory& factory) {
  Publish(goal);  // accepted
  auto set_state = [this, &goal](GoalState state) {
    goal.state = state;
    std::lock_guard lock(mutex_);
    if (active_) active_->state = state;
  };
  std::unique_ptr<GoalTask> task;
  try {
    task = factory();
  } catch (const GoalFailure& failure) {
    Finish(goal, GoalState::kFailed, failure.code(), failure.what());
    return;
  } catch (const std::exception& error) {
    Finish(goal, GoalState::kFailed, "internal", error.what());
    return;
  }
  // The goal owns the devices its task moves: manual commands are refused until it ends.
  const std::string owner = "navigator (goal " + std::to_string(goal.id) + ", " + goal.kind + ")";
  std::vector<std::unique_ptr<DeviceClaim>> claims;
  for (const std::string& device : task->Devices()) {
    claims.push_back(std::make_unique<DeviceClaim>(ownership_, device, owner));
  }
  set_state(GoalState::kActive);
  const GoalFeedback feedback = [this, &goal](nlohmann::json data) { Publish(goal, std::move(data)); };
  try {
    while (true) {
      loop_.Beat();
      if (CancelRequested()) {
        task->Abort();
        Finish(goal, GoalState::kCancelled, "", loop_.stop_requested() ? "the daemon is shutting down" : "");
        return;
      }
      if (!task->Step(feedback)) break;
    }
    goal.result = task->Result();
    Finish(goal, GoalState::kSucceeded, "", "");
  } catch (const GoalFailure& failure) {
    task->Abort();
    Finish(goal, GoalState::kFailed, failure.code(), failure.what());
  } catch (const drivers::DriverError& error) {
    task->Abort();
    Finish(goal, GoalState::kFailed, "device_error", error.what());
  } catch (const std::exception& error) {
    task->Abort();
    Finish(goal, GoalState::kFailed, "internal", error.what());
  }
}

}  // namespace robotd
