#include "daemon/goto_task.h"

#include <cmath>
#include <random>

#include "core/logging.h"
#include "core/options_check.h"
#include "core/units.h"
#include "daemon/goto_picture.h"
#include "drivers/sim/simulation.h"
#include "navigation/map_path.h"
#include "navigation/node_homing.h"
#include "navigation/place_matching.h"
#include "perception/features/detect_features.h"

namespace robotd {

nlohmann::json PoseJson(const drivers::Pose2D& pose) {
  return {{"x_m", pose.x_m}, {"y_m", pose.y_m}, {"theta_deg", pose.theta_rad / kDegree}};
}

namespace {

double SecondsOf(const drivers::DriverSet& drivers) { return drivers.clock->Now().count(); }

}  // namespace

std::string_view AlignmentModeName(AlignmentMode mode) {
  switch (mode) {
    case AlignmentMode::kAuto: return "auto";
    case AlignmentMode::kHeading: return "heading";
    case AlignmentMode::kVisualCompass: return "visual_compass";
  }
  return "?";
}

void GotoOptions::Check() const {
  homing.Check();
  motion.Check();
  OptionsCheck check("GotoOptions");
  if (!homing_detectors.empty()) {
    try {
      perception::ParseDetectorCombination(homing_detectors);
    } catch (const std::invalid_argument& error) {
      check.Fail("homing_detectors", error.what());
    }
  }
  check.InRange("timeout_s", timeout_s, 1, 86400);
  check.InRange("max_replans", max_replans, 0, 100);
  check.InRange("min_confidence", min_confidence, 0, 1);
  check.InRange("relocalize_moves", relocalize_moves, 0, 20);
  check.InRange("relocalize_step_m", relocalize_step_m, 0.05, 5);
  check.InRange("replan_confidence", replan_confidence, 0, 1);
}

// ---- localize -------------------------------------------------------------------------------

LocalizeTask::LocalizeTask(bool single, const PanoramaTaskOptions& panorama, drivers::DriverSet& drivers,
                           FrameMailbox& frames, MapStore& map, LocalizationService& localization)
    : single_(single),
      drivers_(drivers),
      map_(map),
      localization_(localization),
      capture_(panorama, single, drivers, frames) {
  if (auto error = map_.load_error()) throw GoalFailure("map_error", "the map cannot be read: " + *error);
  if (map_.Read([](const navigation::TopologicalMap& m) { return m.nodes().empty(); })) {
    throw GoalFailure("no_map", "the map " + map_.path().string() +
                                    " has no node yet (build one with map.add_node); the robot cannot localize");
  }
}

LocalizeTask::~LocalizeTask() {
  if (thinking_.valid()) thinking_.wait();
}

std::vector<std::string> LocalizeTask::Devices() const {
  if (single_) return {};
  return {"ptu"};
}

bool LocalizeTask::Step(const GoalFeedback& feedback) {
  if (!thinking_.valid()) {
    if (capture_.Step(feedback)) return true;
    feedback({{"phase", "localize"}, {"features", capture_.signature().size()}});
    thinking_ = std::async(std::launch::async, [this] {
      std::vector<std::string> notes;
      auto localizer = localization_.Current(&notes);
      return std::pair{localizer->Localize(capture_.signature()), notes};
    });
    return true;
  }
  if (thinking_.wait_for(std::chrono::milliseconds(50)) != std::future_status::ready) return true;
  auto [result, notes] = thinking_.get();  // rethrows GoalFailure (no_map, map_error)
  result_ = LocalizationJson(result);
  for (const std::string& note : notes) result_["warnings"].push_back(note);
  result_["mode"] = single_ ? "single" : "panorama";
  result_["capture"] = capture_.panorama_result();
  if (drivers_.simulation) {
    result_["true_pose"] = PoseJson(drivers_.simulation->TrueBasePose());
    if (result.localized) {
      const std::string& node_name = result.node_name;  // clang 14 cannot capture a structured binding
      map_.Read([&](const navigation::TopologicalMap& m) {
        const navigation::MapNode* node = m.Find(node_name);
        if (node && node->true_pose) result_["node_true_pose"] = PoseJson(*node->true_pose);
        return 0;
      });
    }
  }
  if (!result.localized) {
    throw GoalFailure("not_localized", "no node of the map matches what the robot sees (best " +
                                           std::to_string(result.inliers) + " inliers)");
  }
  return false;
}

// ---- goto -----------------------------------------------------------------------------------

GotoTask::GotoTask(std::string goal, const GotoOptions& options, const PanoramaTaskOptions& panorama,
                   drivers::DriverSet& drivers, FrameMailbox& frames, MapStore& map, LocalizationService& localization)
    : goal_(std::move(goal)),
      options_(options),
      panorama_options_(panorama),
      drivers_(drivers),
      frames_(frames),
      map_(map),
      localization_(localization) {
  options_.Check();
  if (auto error = map_.load_error()) throw GoalFailure("map_error", "the map cannot be read: " + *error);
  const auto [nodes, known] = map_.Read([&](const navigation::TopologicalMap& m) {
    return std::pair{m.nodes().size(), m.Find(goal_) != nullptr};
  });
  if (nodes == 0) {
    throw GoalFailure("no_map", "no topological map at " + map_.path().string() +
                                    " (build one with map.add_node); the robot cannot localize or plan");
  }
  if (!known) throw GoalFailure("no_path", "the map " + map_.path().string() + " has no node \"" + goal_ + "\"");
  if (!drivers_.base) throw GoalFailure("not_supported", "goto needs a base, and [base] driver is \"none\"");
  if (!drivers_.pan_tilt) throw GoalFailure("not_supported", "goto needs a pan-tilt unit for its panoramas");
  if (!drivers_.base->Health().connected) {
    throw GoalFailure("device_error", "the base is not connected: " + drivers_.base->Health().last_error);
  }
  use_heading_ = options_.alignment == AlignmentMode::kHeading ||
                 (options_.alignment == AlignmentMode::kAuto && drivers_.heading != nullptr);
  if (use_heading_ && !drivers_.heading) {
    throw GoalFailure("not_supported", "navigation.homing.alignment is \"heading\" but [heading] driver is \"none\"");
  }
  started_ = drivers_.clock->Now();
  Record();
  StartCapture(Purpose::kLocalize);
}

GotoTask::~GotoTask() {
  if (thinking_.valid()) thinking_.wait();
}

void GotoTask::Abort() {
  if (capture_) capture_->Abort();
  try {
    drivers_.base->Stop();
  } catch (const std::exception& error) {
    Logger("navigator")->warn("stopping the base failed: {}", error.what());
  }
}

navigation::MapNode GotoTask::Node(const std::string& name) const {
  return map_.Read([&](const navigation::TopologicalMap& m) {
    const navigation::MapNode* node = m.Find(name);
    if (!node) throw GoalFailure("no_path", "node \"" + name + "\" was removed from the map during the goal");
    return *node;
  });
}

void GotoTask::Record() {
  if (drivers_.simulation) true_path_.push_back(drivers_.simulation->TrueBasePose());
  odometry_path_.push_back(drivers_.base->State().odometry);
}

void GotoTask::StartCapture(Purpose purpose) {
  purpose_ = purpose;
  phase_ = Phase::kCapture;
  capture_ = std::make_unique<PlaceCapture>(panorama_options_, false, drivers_, frames_);
}

nlohmann::json GotoTask::Progress() const {
  nlohmann::json progress{{"goal_node", goal_}, {"step", steps_}, {"replans", replans_}};
  if (!path_.empty()) {
    progress["path"] = path_;
    progress["next_node"] = path_[hop_];
    if (hop_ > 0) progress["current_node"] = path_[hop_ - 1];
    double remaining = 0;
    map_.Read([&](const navigation::TopologicalMap& m) {
      for (size_t i = hop_; i + 1 < path_.size(); ++i) {
        for (const navigation::MapEdge& edge : m.edges()) {
          if ((edge.from == path_[i] && edge.to == path_[i + 1]) || (edge.to == path_[i] && edge.from == path_[i + 1])) {
            remaining += navigation::EdgeLength(m, edge);
            break;
          }
        }
      }
      return 0;
    });
    progress["distance_after_next_m"] = remaining;
  }
  if (controller_) progress["path_length_m"] = controller_->path_length_m();
  if (drivers_.simulation) progress["true_pose"] = PoseJson(drivers_.simulation->TrueBasePose());
  progress["alignment"] = use_heading_ ? "heading" : "visual_compass";
  return progress;
}

void GotoTask::Plan(const std::string& from) {
  const auto path = map_.Read(
      [&](const navigation::TopologicalMap& m) { return navigation::ShortestPath(m, from, goal_); });
  if (!path) {
    throw GoalFailure("no_path", "no traversable path from \"" + from + "\" to \"" + goal_ + "\" in the map");
  }
  path_ = path->nodes;
  hop_ = 0;
}

void GotoTask::StartHoming(const GoalFeedback& feedback) {
  target_ = Node(path_[hop_]);
  if (target_.signature.empty()) throw GoalFailure("homing_failed", "node \"" + target_.name + "\" has no features");
  const navigation::HomeAlv home =
      navigation::HomeAlvOfNode(target_, options_.homing_detectors, options_.homing.alv);
  // The node's side of the matched ALV, indexed once per node (Think runs only between steps of
  // this thread, as for target_).
  target_index_.reset();
  if (options_.vector_source == GotoOptions::VectorSource::kMatchedAlv) {
    target_index_ = std::make_unique<navigation::IndexedPlace>(
        navigation::HomingFeatures(target_.signature, options_.homing_detectors), options_.matched_alv.match);
  }
  navigation::HomingOptions homing = options_.homing;
  homing.seed = options_.homing.seed + static_cast<uint64_t>(steps_);
  const std::string target_name = target_.name;
  // The arrival check of ch. 4.3.1: the home-vector criteria say "here"; localization must agree.
  controller_ = std::make_unique<navigation::HomingController>(
      home, homing, [this, target_name](const navigation::PlaceSignature&) {
        arrival_ = localizer_->Localize(capture_->signature());
        return arrival_->localized && arrival_->node_name == target_name;
      });
  arrival_.reset();
  nlohmann::json event = Progress();
  event["phase"] = "homing";
  feedback(event);
  StartCapture(Purpose::kHome);
}

GotoTask::Thought GotoTask::Think(Purpose purpose, const navigation::PlaceSignature& signature,
                                  drivers::Pose2D odometry, std::optional<double> heading) {
  Thought thought;
  thought.purpose = purpose;
  localizer_ = localization_.Current(&thought.notes);
  if (purpose == Purpose::kLocalize) {
    thought.localization = localizer_->Localize(signature);
    return thought;
  }
  const navigation::PlaceSignature features = navigation::HomingFeatures(signature, options_.homing_detectors);
  navigation::HomingObservation observation;
  observation.odometry = odometry;
  observation.stalled = stalled_;
  observation.signature = &features;
  std::optional<navigation::RelativePose> relative;
  if (!use_heading_ || options_.vector_source == GotoOptions::VectorSource::kEssential) {
    relative = navigation::EstimateRelativePose(signature, target_.signature, localizer_->options().matching);
  }
  if (relative && relative->found && options_.vector_source == GotoOptions::VectorSource::kEssential) {
    // The node is at bearing translation_direction + pi from here in the node's frame; a bearing
    // b of the node's frame is b - yaw in this robot's (the yaw's convention, place_matching.h).
    const double direction = navigation::WrapAngle(relative->translation_direction_rad + M_PI - relative->yaw_rad);
    observation.home_vector = navigation::HomeVector{{std::cos(direction), std::sin(direction)}};
  }
  if (target_index_ && (use_heading_ || relative->found)) {
    // b_node = b_here + yaw: the heading difference, or the visual compass's yaw.
    const double yaw =
        use_heading_ ? heading.value_or(odometry.theta_rad) - target_.heading_rad : relative->yaw_rad;
    const navigation::MatchedHomeVector matched = navigation::ComputeMatchedHomeVector(
        navigation::IndexedPlace(features, options_.matched_alv.match), *target_index_, yaw, options_.matched_alv);
    if (matched.valid) observation.home_vector = matched.vector;  // else the controller's ALV
  }
  if (use_heading_) {
    observation.alignment = {navigation::AlignmentSource::kHeading, heading.value_or(odometry.theta_rad)};
  } else {
    if (relative->found) {
      observation.alignment = {navigation::AlignmentSource::kVisualCompass, relative->yaw_rad};
    } else {
      observation.signature = nullptr;  // no compass: the view is lost for homing (ch. 4.3.1 limit 2)
    }
  }
  thought.action = controller_->Step(observation);
  return thought;
}

bool GotoTask::Step(const GoalFeedback& feedback) {
  try {
    return StepPhase(feedback);
  } catch (const GoalFailure&) {
    Record();
    WritePicture();  // a failed goal's path is the one people most want to see
    throw;
  }
}

void GotoTask::WritePicture() {
  if (options_.picture_path.empty()) return;
  try {
    // Drawn from the map in place: a copy would duplicate every node's descriptors for a picture.
    map_.Read([&](const navigation::TopologicalMap& map) {
      WriteGotoPicture(options_.picture_path, map, drivers_.simulation.get(), true_path_, odometry_path_, path_);
      return 0;
    });
    result_["picture"] = options_.picture_path.string();
  } catch (const std::exception& error) {
    Logger("navigator")->warn("goto: the path picture was not written: {}", error.what());
  }
}

bool GotoTask::StepPhase(const GoalFeedback& feedback) {
  if ((drivers_.clock->Now() - started_).count() > options_.timeout_s) {
    throw GoalFailure("timeout", "the goal took longer than navigation.homing.timeout_s = " +
                                     FormatOptionNumber(options_.timeout_s) + " s");
  }
  // Every step of the drive was decided on what the camera saw: with the camera gone the robot
  // must not drive on blind to the end of a move (the navigator then stops the base).
  RequireCameraFrames(frames_);
  switch (phase_) {
    case Phase::kCapture: {
      if (capture_->Step(feedback)) return true;
      ++captures_;
      capture_s_ += capture_->elapsed_s();
      phase_ = Phase::kThink;
      thinking_ = std::async(std::launch::async,
                             [this, purpose = purpose_, odometry = capture_->odometry(),
                              heading = capture_->heading_rad()] {
                               return Think(purpose, capture_->signature(), odometry, heading);
                             });
      return true;
    }
    case Phase::kThink: {
      if (thinking_.wait_for(std::chrono::milliseconds(50)) != std::future_status::ready) return true;
      Conclude(thinking_.get(), feedback);
      return phase_ != Phase::kDone;
    }
    case Phase::kMove:
      StepMotion(feedback);
      return true;
    case Phase::kDone:
      return false;
  }
  return false;
}

void GotoTask::Conclude(Thought thought, const GoalFeedback& feedback) {
  auto log = Logger("navigator");
  if (!thought.notes.empty()) feedback({{"phase", "notes"}, {"warnings", thought.notes}});  // logged already
  if (thought.purpose == Purpose::kLocalize) {
    const navigation::LocalizationResult& where = thought.localization;
    nlohmann::json event = LocalizationJson(where);
    event["phase"] = "localized";
    feedback(event);
    if (!where.localized || where.confidence < options_.min_confidence) {
      const std::string why =
          where.localized ? "the robot is most likely at \"" + where.node_name + "\", but only with confidence " +
                                FormatOptionNumber(where.confidence) + " (below navigation.homing.min_confidence)"
                          : "no node of the map matches what the robot sees";
      if (relocalize_moves_ >= options_.relocalize_moves) {
        const std::string moves = relocalize_moves_ == 1 ? " short move" : " short moves";
        throw GoalFailure("not_localized", why + (relocalize_moves_ > 0
                                                      ? ", also after " + std::to_string(relocalize_moves_) + moves
                                                      : std::string()));
      }
      // A short move in a random direction, then localize again.
      ++relocalize_moves_;
      std::mt19937_64 random(options_.homing.seed + 7919 * static_cast<uint64_t>(relocalize_moves_));
      const double turn = std::uniform_real_distribution<double>(-M_PI, M_PI)(random);
      log->info("goto: {}; moving {} m to localize again (move {} of {})", why,
                FormatOptionNumber(options_.relocalize_step_m), relocalize_moves_, options_.relocalize_moves);
      feedback({{"phase", "relocalize"},
                {"move", relocalize_moves_},
                {"turn_deg", turn / kDegree},
                {"distance_m", options_.relocalize_step_m},
                {"reason", why}});
      StartMotion(turn, options_.relocalize_step_m, false);
      motion_is_relocalize_ = true;
      return;
    }
    Plan(where.node_name);
    StartHoming(feedback);
    return;
  }
  // A homing step.
  const navigation::HomingAction& action = thought.action;
  last_action_ = action;
  ++steps_;
  nlohmann::json event = Progress();
  event["phase"] = "homing";
  event["action"] = action.kind == navigation::HomingActionKind::kArrived ? "arrived"
                    : action.kind == navigation::HomingActionKind::kFailed ? "failed"
                    : action.kind == navigation::HomingActionKind::kTurn   ? "turn"
                                                                           : "move";
  event["reason"] = std::string(navigation::MoveReasonName(action.reason));
  event["home_vector"] = {{"x", action.home_vector.robot_frame[0]},
                          {"y", action.home_vector.robot_frame[1]},
                          {"magnitude", action.home_vector.magnitude()},
                          {"direction_deg", action.home_vector.direction_rad() / kDegree}};
  event["features"] = action.feature_count;
  event["message"] = action.message;
  feedback(event);

  if (action.kind == navigation::HomingActionKind::kFailed) {
    throw GoalFailure("homing_failed", "homing to \"" + target_.name + "\" stopped: " +
                                           std::string(navigation::HomingLimitName(action.limit)) + " (" +
                                           action.message + ")");
  }
  // The arrival check localized the robot at another node: it is elsewhere, plan from there.
  if (action.kind != navigation::HomingActionKind::kArrived && arrival_ && arrival_->localized &&
      arrival_->node_name != target_.name && arrival_->runner_up_name != target_.name &&
      arrival_->confidence >= options_.replan_confidence) {
    if (++replans_ > options_.max_replans) {
      throw GoalFailure("homing_failed", "the robot keeps arriving at other nodes than planned (" +
                                             std::to_string(replans_ - 1) + " re-plans)");
    }
    log->info("goto: homing to \"{}\" found the robot at \"{}\": re-planning", target_.name, arrival_->node_name);
    feedback({{"phase", "replan"}, {"at", arrival_->node_name}, {"expected", target_.name}});
    Plan(arrival_->node_name);
    StartHoming(feedback);
    return;
  }
  if (action.kind == navigation::HomingActionKind::kArrived) {
    const double yaw = arrival_ ? arrival_->yaw_rad : 0.0;
    feedback({{"phase", "arrived"}, {"node", target_.name}, {"steps", controller_->steps()},
              {"confidence", arrival_ ? arrival_->confidence : 0.0}});
    if (hop_ + 1 >= path_.size()) {
      Succeed();
      return;
    }
    const navigation::MapNode from = target_;
    ++hop_;
    const navigation::MapNode to = Node(path_[hop_]);
    if (options_.approach) {
      const navigation::ApproachMove move = navigation::ApproachBetween(from, to, yaw);
      nlohmann::json approach = Progress();
      approach["phase"] = "approach";
      approach["turn_deg"] = move.turn_rad / kDegree;
      approach["distance_m"] = move.distance_m;
      feedback(approach);
      target_ = to;
      StartMotion(move.turn_rad, move.distance_m, true);
      return;
    }
    StartHoming(feedback);
    return;
  }
  if (action.kind == navigation::HomingActionKind::kTurn) {
    StartMotion(action.turn_rad, 0, false);
  } else {
    StartMotion(action.direction_rad, action.distance_m, false);
  }
}

void GotoTask::StartMotion(double turn_rad, double distance_m, bool approach) {
  motion_ = std::make_unique<navigation::BaseMotion>(turn_rad, distance_m, options_.motion);
  motion_is_approach_ = approach;
  motion_is_relocalize_ = false;
  phase_ = Phase::kMove;
}

void GotoTask::StepMotion(const GoalFeedback& feedback) {
  const drivers::BaseState state = drivers_.base->State();
  const navigation::VelocitySetpoint setpoint = motion_->Step(state, SecondsOf(drivers_));
  if (motion_->status() == navigation::MotionStatus::kRunning) {
    drivers_.base->SetVelocity(setpoint.linear_mps, setpoint.angular_radps);
    drivers_.clock->SleepFor(Seconds(0.05));
    if (odometry_path_.empty() || std::hypot(state.odometry.x_m - odometry_path_.back().x_m,
                                             state.odometry.y_m - odometry_path_.back().y_m) > 0.05) {
      Record();
    }
    return;
  }
  drivers_.base->Stop();
  Record();
  stalled_ = motion_->status() == navigation::MotionStatus::kStalled ||
             motion_->status() == navigation::MotionStatus::kTimedOut;
  if (motion_is_relocalize_) {
    stalled_ = false;  // a wall in the way only shortens the move; the view has changed either way
    StartCapture(Purpose::kLocalize);
    return;
  }
  if (motion_is_approach_) {
    if (stalled_) {
      feedback({{"phase", "approach"}, {"stalled", true}, {"driven_m", motion_->driven_m()}});
    }
    stalled_ = false;  // the approach is not homing's: homing starts from wherever it ended
    StartHoming(feedback);
    return;
  }
  StartCapture(Purpose::kHome);
}

void GotoTask::Succeed() {
  phase_ = Phase::kDone;
  result_ = {{"node", goal_},
             {"path", path_},
             {"homing_steps", steps_},
             {"replans", replans_},
             {"relocalize_moves", relocalize_moves_},
             {"captures", captures_},
             {"capture_s", capture_s_},
             {"time_s", (drivers_.clock->Now() - started_).count()},
             {"alignment", use_heading_ ? "heading" : "visual_compass"}};
  if (arrival_) result_["localization"] = LocalizationJson(*arrival_);
  double odometry_path_m = 0;
  for (size_t i = 1; i < odometry_path_.size(); ++i) {
    odometry_path_m += std::hypot(odometry_path_[i].x_m - odometry_path_[i - 1].x_m,
                                  odometry_path_[i].y_m - odometry_path_[i - 1].y_m);
  }
  result_["path_length_m"] = odometry_path_m;
  result_["odometry"] = PoseJson(odometry_path_.back());
  if (drivers_.simulation) {
    const drivers::Pose2D truth = drivers_.simulation->TrueBasePose();
    result_["true_pose"] = PoseJson(truth);
    if (target_.true_pose) {
      result_["node_true_pose"] = PoseJson(*target_.true_pose);
      result_["true_error_m"] = std::hypot(truth.x_m - target_.true_pose->x_m, truth.y_m - target_.true_pose->y_m);
    }
  }
  WritePicture();
}

}  // namespace robotd
