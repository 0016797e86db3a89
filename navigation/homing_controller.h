#pragma once
// ALV homing as a step-wise state machine (thesis ch. 4): the caller captures a panorama, hands the
// controller what it saw (signature, alignment, odometry, stall flag) and executes the action it
// returns, then repeats. No threads, no I/O, no clock: the daemon's navigator is a thin loop
//   for (;;) { obs = Capture(); action = controller.Step(obs); if (action.finished()) break; Execute(action);
//   }
// and cancellation happens between steps. Randomness (zero or lost home vectors, stall turns) comes
// from a seeded generator, so a run repeats.
#include <cstdint>
#include <functional>
#include <optional>
#include <random>
#include <string>
#include <string_view>

#include "drivers/base.h"
#include "navigation/average_landmark_vector.h"
#include "navigation/place_signature.h"

namespace robotd::navigation {

struct HomingOptions {
  AlvOptions alv;        // elevation filter and lost-view threshold of both ALVs
  double step_m = 0.25;  // distance driven per step; about one grid spacing of ch. 4.3.2
  // Arrival by home-vector change: each reversal of the home vector (turn by more than
  // reversal_angle_rad between two steps: the robot passed home) halves the step; once the step is
  // below min_step_m the robot is oscillating within about min_step_m of home.
  double reversal_angle_rad = 110.0 * M_PI / 180.0;  // well beyond the ~30 deg median error of Table 4.4
  double min_step_m = 0.04;                          // arrival once the halved step falls below this
  // Arrival by magnitude: |ALV(current) - ALV(home)| below this (unitless, a difference of means of
  // unit vectors). 0.02 ~ 4 cm at 2 m from the landmarks; noise keeps real runs above it, so the
  // reversal criterion usually decides.
  double arrival_magnitude = 0.02;
  // A home vector shorter than this is "zero" (ch. 4.1). Shorter than arrival_magnitude it is first
  // an arrival candidate; when the localization check refuses, the robot makes a random move.
  double zero_magnitude = 1e-4;
  double random_step_m = 0.15;  // length of a random move (ch. 4.1: "a small distance")
  // Limits of ch. 4.3.1.
  int max_steps = 2000;        // limit 1: at most 2000 steps (iterations)
  int max_lost_views = 5;      // limit 2: the view may be lost at most 5 times in a row
  double max_path_ratio = 10;  // limit 3: path at most 10x the straight start-home distance
  // The straight distance is unknown without ground truth. When the caller gives none
  // (straight_distance_m <= 0) it is estimated as the largest odometric distance from the start
  // seen so far (equal to the straight distance once home is reached), never below this floor,
  // so that the first short steps cannot trip the limit.
  double straight_distance_m = 0;
  double min_straight_distance_m = 0.5;
  // Stall handling: back off, turn by +-stall_turn_rad, drive detour_m, then home again; the side
  // is random at the first stall and kept while the stalls repeat (so the detours follow the
  // obstacle); more than max_stall_retries stalls without a clean homing step in between fail.
  double back_off_m = 0.2;
  double stall_turn_rad = 60.0 * M_PI / 180.0;
  double detour_m = 0.3;
  int max_stall_retries = 3;
  uint64_t seed = 1;  // random moves and stall-turn signs

  void Check() const;
};

// What the robot perceived after executing the previous action.
struct HomingObservation {
  const PlaceSignature* signature = nullptr;  // the new panorama; nullptr when capture failed (lost view)
  Alignment alignment;                        // heading or visual-compass yaw of this panorama
  drivers::Pose2D odometry;                   // base odometry at capture
  bool stalled = false;                       // the base stalled during the previous action
  // A home vector found by other means (e.g. the direction of the essential matrix between this
  // panorama and home's, thesis ch. 3.2), in the current robot frame: used instead of the ALV's
  // when set. `signature` must still be set (nullptr remains a lost view).
  std::optional<HomeVector> home_vector;
};

enum class HomingActionKind {
  kMove,     // turn in place by direction_rad, then drive distance_m (negative: backwards)
  kTurn,     // turn in place by turn_rad
  kArrived,  // at home: stop
  kFailed,   // a limit hit: stop; `limit` says which
};

enum class HomingLimit { kNone, kMaxSteps, kPathTooLong, kLostView, kStalled };
std::string_view HomingLimitName(HomingLimit limit);  // "max_steps", "path_too_long", ...

// Why the controller chose a move, for feedback.
enum class MoveReason {
  kNone,
  kHomeVector,
  kZeroVector,
  kLostViewPrevious,
  kLostViewRandom,
  kBackOff,
  kStallTurn,
  kDetour
};
std::string_view MoveReasonName(MoveReason reason);

struct HomingAction {
  HomingActionKind kind = HomingActionKind::kMove;
  double distance_m = 0;     // kMove
  double direction_rad = 0;  // kMove: robot frame, counter-clockwise from forward
  double turn_rad = 0;       // kTurn
  MoveReason reason = MoveReason::kNone;
  HomingLimit limit = HomingLimit::kNone;  // kFailed
  std::string message;                     // human-readable summary (feedback, logs)
  // Feedback: the home vector of this step (zero when none), the alignment in use, features used.
  HomeVector home_vector;
  AlignmentSource alignment = AlignmentSource::kHeading;
  int feature_count = 0;

  bool finished() const { return kind == HomingActionKind::kArrived || kind == HomingActionKind::kFailed; }
};

class HomingController {
 public:
  // Optional localization check against the home node (the "localization check"): called
  // with the current signature when the home-vector criteria say "arrived"; false means "not
  // there yet" and homing continues with a fresh step length.
  using ArrivalCheck = std::function<bool(const PlaceSignature&)>;

  HomingController(HomeAlv home, const HomingOptions& options, ArrivalCheck arrival_check = {});

  HomingAction Step(const HomingObservation& observation);

  int steps() const { return steps_; }
  double path_length_m() const { return path_length_m_; }
  double step_length_m() const { return step_m_; }
  const HomeAlv& home() const { return home_; }
  const HomingOptions& options() const { return options_; }

 private:
  enum class StallPhase { kNone, kBackingOff, kTurning, kDetouring };

  HomingAction Finish(HomingActionKind kind, HomingLimit limit, std::string message);
  HomingAction MoveAlong(double direction_rad, double distance_m, MoveReason reason);
  HomingAction RandomMove(MoveReason reason);
  double StraightDistanceEstimateM() const;

  HomeAlv home_;
  HomingOptions options_;
  ArrivalCheck arrival_check_;
  std::mt19937_64 random_;

  int steps_ = 0;
  double path_length_m_ = 0;
  std::optional<drivers::Pose2D> start_, last_odometry_;
  double max_displacement_m_ = 0;
  double step_m_ = 0;
  int lost_views_ = 0;
  int stalls_ = 0;
  StallPhase stall_phase_ = StallPhase::kNone;
  double stall_turn_sign_ = 1;
  // The last home vector's direction in the odometry frame (robot direction + odometry yaw), so it
  // can be compared with or reused after the robot turned.
  std::optional<double> previous_direction_odom_rad_;
  double odometry_yaw_rad_ = 0;
  AlignmentSource alignment_ = AlignmentSource::kHeading;
  std::optional<HomingAction> final_;
};

}  // namespace robotd::navigation
