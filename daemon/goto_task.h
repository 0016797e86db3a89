#pragma once
// The daemon's main job: `goto <node>` (thesis ch. 3 and 4), and `localize`, its first step.
//   localize: panorama (or one view) -> vocabulary-tree re-ranking -> essential-matrix check.
//   goto:     localize at node A; Dijkstra from A to the goal over the map's edges; home to A with
//             ALV homing; then for each next node: drive the odometric approach along the nodes'
//             pose hints, ALV-home to the node, re-localize on arrival (and re-plan when the robot
//             turns out to be at another node).
// Every homing step is a capture (panorama), a think on a worker thread (ALV, alignment, the
// homing controller, the arrival check by localization) and a base move; between any two steps
// the navigator can cancel. The algorithms are navigation/'s; this file is the glue.
#include <future>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "daemon/frame_mailbox.h"
#include "daemon/goal_task.h"
#include "daemon/localization_service.h"
#include "daemon/map_store.h"
#include "daemon/panorama_task.h"
#include "daemon/place_capture.h"
#include "drivers/driver_set.h"
#include "navigation/base_motion.h"
#include "navigation/homing_controller.h"
#include "navigation/matched_alv.h"

namespace robotd {

// How homing aligns the current panorama with the node's (thesis ch. 4.1 needs a compass).
enum class AlignmentMode {
  kAuto,           // the Heading device when there is one, else the visual compass
  kHeading,        // the Heading device (compass, or odometry when [heading] driver = "odometry")
  kVisualCompass,  // the yaw of the essential matrix between the panorama and the node's
};
std::string_view AlignmentModeName(AlignmentMode mode);  // "auto", "heading", "visual_compass"

struct GotoOptions {
  navigation::HomingOptions homing;  // step length, arrival criteria, limits (ch. 4.3.1), stalls
  // Features averaged into the ALV (ch. 4.3.2: MSER, "M"; "D" for DoG; must be among the
  // [navigation] detectors the panoramas are taken with).
  std::string homing_detectors = "M";
  AlignmentMode alignment = AlignmentMode::kAuto;
  // Where the home vector comes from: the ALV (thesis ch. 4; its direction errs by 20-30 degrees
  // in rooms, Table 4.4), or the direction of the planar essential matrix between the panorama and
  // the node's (ch. 3.2; a few degrees, but it needs the node's features in view). "essential"
  // falls back to the ALV for a step whose essential matrix is not found. "matched_alv": the ALV
  // over the landmarks this panorama and the node's have in common (navigation/matched_alv.h,
  // docs/homing.md), falling back to the ALV below its minimum of matches. It uses
  // homing_detectors (MSER by default; DoG is better for it on the grids, but the daemon's
  // panoramas have none) and its own band filter (matched_alv.alv), not homing.alv's.
  enum class VectorSource { kAlv, kEssential, kMatchedAlv } vector_source = VectorSource::kEssential;
  navigation::MatchedAlvOptions matched_alv;  // for kMatchedAlv
  navigation::BaseMotionOptions motion;
  // Drive the odometric approach between two nodes before homing (the ALV's catchment area is a
  // room, not a floor); false homes the whole way, as in the thesis.
  bool approach = true;
  // The whole goal gives up after this long, seconds (a 16 m floor takes about 10 minutes).
  double timeout_s = 1800;
  // Re-localizations at a node other than the one homed to, before the goal gives up.
  int max_replans = 3;
  // The start localization counts only with at least this confidence (LocalizationResult::
  // confidence). Low: two nodes 1 m apart share most of their view (confidence ~0.25 between
  // them), and homing to the nearer-looking one is right either way.
  double min_confidence = 0.05;
  // A start localization below min_confidence (or none) is retried after a short move in a random
  // direction (ch. 4.1's answer to a vanishing home vector; between two nodes of a corridor the
  // view is ambiguous, a step along it is not), at most this many times before not_localized.
  int relocalize_moves = 2;
  double relocalize_step_m = 0.4;  // length of such a move
  // A re-plan (the arrival check localized the robot at another node) needs this much.
  double replan_confidence = 0.3;
  // Where the picture of the last goal's path is written ("" = none).
  std::filesystem::path picture_path;
  void Check() const;  // throws std::invalid_argument naming the field
};

// A pose as the protocol reports it: {"x_m", "y_m", "theta_deg"}.
nlohmann::json PoseJson(const drivers::Pose2D& pose);

// `localize`: which node the robot is at, with yaw and confidence.
class LocalizeTask : public GoalTask {
 public:
  LocalizeTask(bool single, const PanoramaTaskOptions& panorama, drivers::DriverSet& drivers, FrameMailbox& frames,
               MapStore& map, LocalizationService& localization);
  ~LocalizeTask() override;
  std::vector<std::string> Devices() const override;
  bool Step(const GoalFeedback& feedback) override;
  void Abort() override { capture_.Abort(); }
  nlohmann::json Result() const override { return result_; }

 private:
  bool single_;
  drivers::DriverSet& drivers_;
  MapStore& map_;
  LocalizationService& localization_;
  PlaceCapture capture_;
  std::future<std::pair<navigation::LocalizationResult, std::vector<std::string>>> thinking_;
  nlohmann::json result_;
};

class GotoTask : public GoalTask {
 public:
  GotoTask(std::string goal, const GotoOptions& options, const PanoramaTaskOptions& panorama,
           drivers::DriverSet& drivers, FrameMailbox& frames, MapStore& map, LocalizationService& localization);
  ~GotoTask() override;
  std::vector<std::string> Devices() const override { return {"ptu", "base"}; }
  bool Step(const GoalFeedback& feedback) override;
  void Abort() override;
  nlohmann::json Result() const override { return result_; }

 private:
  enum class Phase { kCapture, kThink, kMove, kDone };
  enum class Purpose { kLocalize, kHome };
  struct Thought {  // what a worker concluded from one capture
    Purpose purpose = Purpose::kLocalize;
    navigation::LocalizationResult localization;  // kLocalize
    navigation::HomingAction action;              // kHome
    std::vector<std::string> notes;
  };

  bool StepPhase(const GoalFeedback& feedback);
  void WritePicture();
  void StartCapture(Purpose purpose);
  Thought Think(Purpose purpose, const navigation::PlaceSignature& signature, drivers::Pose2D odometry,
                std::optional<double> heading);
  void Conclude(Thought thought, const GoalFeedback& feedback);
  void Plan(const std::string& from);
  void StartHoming(const GoalFeedback& feedback);
  void StartMotion(double turn_rad, double distance_m, bool approach);
  void StepMotion(const GoalFeedback& feedback);
  void Record();
  void Succeed();
  navigation::MapNode Node(const std::string& name) const;
  nlohmann::json Progress() const;

  std::string goal_;
  GotoOptions options_;
  PanoramaTaskOptions panorama_options_;
  drivers::DriverSet& drivers_;
  FrameMailbox& frames_;
  MapStore& map_;
  LocalizationService& localization_;
  std::shared_ptr<const navigation::Localizer> localizer_;
  bool use_heading_ = false;

  Phase phase_ = Phase::kCapture;
  Purpose purpose_ = Purpose::kLocalize;
  std::unique_ptr<PlaceCapture> capture_;
  std::future<Thought> thinking_;
  std::unique_ptr<navigation::BaseMotion> motion_;
  bool motion_is_approach_ = false;
  bool motion_is_relocalize_ = false;  // a move before localizing again (relocalize_moves)
  bool stalled_ = false;

  std::vector<std::string> path_;  // nodes still to reach, path_[hop_] is the one homed to now
  size_t hop_ = 0;
  std::unique_ptr<navigation::HomingController> controller_;
  navigation::MapNode target_;
  std::unique_ptr<navigation::IndexedPlace> target_index_;  // its homing features, for kMatchedAlv
  std::optional<navigation::LocalizationResult> arrival_;  // the last arrival check's localization
  navigation::HomingAction last_action_;
  int steps_ = 0, replans_ = 0, captures_ = 0, relocalize_moves_ = 0;
  double capture_s_ = 0;

  Seconds started_{0};
  std::vector<drivers::Pose2D> true_path_, odometry_path_;
  nlohmann::json result_;
};

}  // namespace robotd
