#include "daemon/navigator.h"

#include "core/logging.h"
#include "core/options_check.h"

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
  nlohmann::json json{{"goal_id", goal.id}, {"node", goal.node}, {"state", ToString(goal.state)}};
  if (!goal.error_code.empty()) json["error"] = {{"code", goal.error_code}, {"message", goal.message}};
  return json;
}
}  // namespace

void NavigatorOptions::Check() const {
  OptionsCheck("NavigatorOptions").NotEmpty("map_path", map_path.native());
}

Navigator::Navigator(NavigatorOptions options, EventHub& events, DeviceOwnership& ownership)
    : options_(std::move(options)), events_(events), ownership_(ownership) {
  options_.Check();
}

Navigator::~Navigator() { Stop(); }

void Navigator::Start() {
  loop_.Start([this] { Step(); });
}

void Navigator::Stop() {
  {
    std::lock_guard lock(mutex_);
    cancel_requested_ = true;
  }
  loop_.Stop();
}

uint64_t Navigator::Submit(const std::string& node, uint64_t client_id) {
  std::lock_guard lock(mutex_);
  if (active_ || pending_) {
    const uint64_t busy_id = active_ ? active_->id : pending_->id;
    throw GoalError(GoalError::Reason::kBusy,
                    "goal " + std::to_string(busy_id) + " is still running; cancel it first");
  }
  GoalRecord goal;
  goal.id = next_goal_id_++;
  goal.node = node;
  goal.client_id = client_id;
  pending_ = goal;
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

nlohmann::json Navigator::Status() const {
  std::lock_guard lock(mutex_);
  nlohmann::json status{{"state", active_ || pending_ ? "busy" : "idle"}, {"map", options_.map_path.string()}};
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
  Publish(goal);
  Logger("navigator")->info("goal {} ({}) {}{}", goal.id, goal.node, ToString(state),
                            goal.message.empty() ? "" : ": " + goal.message);
}

void Navigator::Step() {
  GoalRecord goal;
  {
    std::lock_guard lock(mutex_);
    if (pending_) {
      active_ = std::move(pending_);
      pending_.reset();
      goal = *active_;
    }
  }
  if (goal.id == 0) {
    // Submit() wakes the loop; the timeout only bounds how stale the heartbeat gets.
    loop_.WaitFor(std::chrono::milliseconds(250));
    return;
  }
  Run(goal);
  std::lock_guard lock(mutex_);
  last_ = goal;
  active_.reset();
}

void Navigator::Run(GoalRecord& goal) {
  Publish(goal);  // accepted
  // The goal owns the motors: manual commands are refused until it ends.
  const std::string owner = "navigator (goal " + std::to_string(goal.id) + ")";
  DeviceClaim ptu(ownership_, "ptu", owner);
  DeviceClaim base(ownership_, "base", owner);
  goal.state = GoalState::kActive;
  {
    std::lock_guard lock(mutex_);
    active_->state = goal.state;
    if (cancel_requested_) {
      Finish(goal, GoalState::kCancelled, "", "cancelled before start");
      return;
    }
  }
  Publish(goal, {{"phase", "loading_map"}});
  std::error_code ec;
  if (!std::filesystem::exists(options_.map_path, ec)) {
    Finish(goal, GoalState::kFailed, "no_map",
           "no topological map at " + options_.map_path.string() + "; the robot cannot localize or plan");
    return;
  }
  Finish(goal, GoalState::kFailed, "no_map",
         "map file " + options_.map_path.string() + " exists but this build has no navigation layer to load it");
}

}  // namespace robotd
