#include "navigation/homing_controller.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "core/enum_names.h"

namespace robotd::navigation {

namespace {

void Require(bool condition, std::string_view field, std::string_view range, double value) {
  if (!condition)
    throw std::invalid_argument(fmt::format("HomingOptions.{}: must be {}, got {}", field, range, value));
}

}  // namespace

void HomingOptions::Check() const {
  alv.Check();
  Require(step_m > 0 && step_m <= 5, "step_m", "in (0, 5]", step_m);
  Require(reversal_angle_rad > M_PI / 2 && reversal_angle_rad <= M_PI, "reversal_angle_rad", "in (pi/2, pi]",
          reversal_angle_rad);
  Require(min_step_m > 0 && min_step_m < step_m, "min_step_m", "in (0, step_m)", min_step_m);
  Require(arrival_magnitude >= 0 && arrival_magnitude < 2, "arrival_magnitude", "in [0, 2)",
          arrival_magnitude);
  Require(zero_magnitude >= 0 && zero_magnitude < 2, "zero_magnitude", "in [0, 2)", zero_magnitude);
  Require(random_step_m > 0 && random_step_m <= 5, "random_step_m", "in (0, 5]", random_step_m);
  Require(max_steps >= 1, "max_steps", ">= 1", max_steps);
  Require(max_lost_views >= 0, "max_lost_views", ">= 0", max_lost_views);
  Require(max_path_ratio > 1, "max_path_ratio", "> 1", max_path_ratio);
  Require(straight_distance_m >= 0, "straight_distance_m", ">= 0", straight_distance_m);
  Require(min_straight_distance_m > 0, "min_straight_distance_m", "> 0", min_straight_distance_m);
  Require(back_off_m >= 0 && back_off_m <= 2, "back_off_m", "in [0, 2]", back_off_m);
  Require(stall_turn_rad > 0 && stall_turn_rad <= M_PI, "stall_turn_rad", "in (0, pi]", stall_turn_rad);
  Require(detour_m >= 0 && detour_m <= 5, "detour_m", "in [0, 5]", detour_m);
  Require(max_stall_retries >= 0, "max_stall_retries", ">= 0", max_stall_retries);
}

constexpr EnumName<HomingLimit> kHomingLimitNames[] = {{HomingLimit::kNone, "none"},
                                                       {HomingLimit::kMaxSteps, "max_steps"},
                                                       {HomingLimit::kPathTooLong, "path_too_long"},
                                                       {HomingLimit::kLostView, "lost_view"},
                                                       {HomingLimit::kStalled, "stalled"}};

constexpr EnumName<MoveReason> kMoveReasonNames[] = {{MoveReason::kNone, "none"},
                                                     {MoveReason::kHomeVector, "home_vector"},
                                                     {MoveReason::kZeroVector, "zero_vector_random"},
                                                     {MoveReason::kLostViewPrevious, "lost_view_previous"},
                                                     {MoveReason::kLostViewRandom, "lost_view_random"},
                                                     {MoveReason::kBackOff, "stall_back_off"},
                                                     {MoveReason::kStallTurn, "stall_turn"},
                                                     {MoveReason::kDetour, "stall_detour"}};

std::string_view HomingLimitName(HomingLimit limit) { return NameIn(kHomingLimitNames, limit, "?"); }

std::string_view MoveReasonName(MoveReason reason) { return NameIn(kMoveReasonNames, reason, "?"); }

HomingController::HomingController(HomeAlv home, const HomingOptions& options, ArrivalCheck arrival_check)
    : home_(std::move(home)),
      options_(options),
      arrival_check_(std::move(arrival_check)),
      random_(options.seed) {
  options_.Check();
  const bool same_band = options_.alv.filter != ElevationFilter::kAroundHorizon ||
                         home_.options.band_half_width_rad == options_.alv.band_half_width_rad;
  if (home_.options.filter != options_.alv.filter || !same_band ||
      home_.options.bearing_bin_rad != options_.alv.bearing_bin_rad) {
    throw std::invalid_argument(fmt::format(
        "HomingController: the home ALV was computed with filter \"{}\" (band {:g} rad, bins {:g} rad), the "
        "options ask for \"{}\" (band {:g} rad, bins {:g} rad)",
        ElevationFilterName(home_.options.filter), home_.options.band_half_width_rad,
        home_.options.bearing_bin_rad, ElevationFilterName(options_.alv.filter),
        options_.alv.band_half_width_rad, options_.alv.bearing_bin_rad));
  }
  step_m_ = options_.step_m;
}

double HomingController::StraightDistanceEstimateM() const {
  const double straight =
      options_.straight_distance_m > 0 ? options_.straight_distance_m : max_displacement_m_;
  return std::max(straight, options_.min_straight_distance_m);
}

HomingAction HomingController::Finish(HomingActionKind kind, HomingLimit limit, std::string message) {
  HomingAction action;
  action.kind = kind;
  action.limit = limit;
  action.message = std::move(message);
  action.alignment = alignment_;
  final_ = action;
  return action;
}

HomingAction HomingController::MoveAlong(double direction_rad, double distance_m, MoveReason reason) {
  HomingAction action;
  action.kind = HomingActionKind::kMove;
  action.direction_rad = WrapAngle(direction_rad);
  action.distance_m = distance_m;
  action.reason = reason;
  action.alignment = alignment_;
  action.message = fmt::format("{}: {:.2f} m at {:.0f} deg", MoveReasonName(reason), distance_m,
                               action.direction_rad * 180 / M_PI);
  return action;
}

HomingAction HomingController::RandomMove(MoveReason reason) {
  // ch. 4.1 / 4.3.1: a vector of random orientation and (bounded) random length.
  std::uniform_real_distribution<double> angle(-M_PI, M_PI);
  std::uniform_real_distribution<double> length(0.5, 1.0);
  const double direction = angle(random_);
  return MoveAlong(direction, options_.random_step_m * length(random_), reason);
}

HomingAction HomingController::Step(const HomingObservation& observation) {
  if (final_) return *final_;
  alignment_ = observation.alignment.source;
  ++steps_;

  // Path bookkeeping from odometry (limit 3).
  const drivers::Pose2D& pose = observation.odometry;
  if (!start_) start_ = pose;
  if (last_odometry_)
    path_length_m_ += std::hypot(pose.x_m - last_odometry_->x_m, pose.y_m - last_odometry_->y_m);
  last_odometry_ = pose;
  odometry_yaw_rad_ = pose.theta_rad;
  max_displacement_m_ =
      std::max(max_displacement_m_, std::hypot(pose.x_m - start_->x_m, pose.y_m - start_->y_m));

  if (steps_ > options_.max_steps) {
    return Finish(HomingActionKind::kFailed, HomingLimit::kMaxSteps,
                  fmt::format("{} steps without arriving (limit {})", steps_ - 1, options_.max_steps));
  }
  if (path_length_m_ > options_.max_path_ratio * StraightDistanceEstimateM()) {
    return Finish(HomingActionKind::kFailed, HomingLimit::kPathTooLong,
                  fmt::format("path {:.2f} m exceeds {:g} x the straight distance {:.2f} m", path_length_m_,
                              options_.max_path_ratio, StraightDistanceEstimateM()));
  }

  // Stalls: back off, turn, detour, then home again (the retry).
  if (observation.stalled) {
    if (++stalls_ > options_.max_stall_retries) {
      return Finish(
          HomingActionKind::kFailed, HomingLimit::kStalled,
          fmt::format("stalled {} times in a row (limit {} retries)", stalls_, options_.max_stall_retries));
    }
    // The side is drawn at the first stall of an episode and kept for the next ones, so repeated
    // detours walk along the obstacle instead of dithering in front of it.
    if (stalls_ == 1) stall_turn_sign_ = std::bernoulli_distribution(0.5)(random_) ? 1.0 : -1.0;
    stall_phase_ = StallPhase::kBackingOff;
    return MoveAlong(0, -options_.back_off_m, MoveReason::kBackOff);
  }
  if (stall_phase_ == StallPhase::kBackingOff) {
    stall_phase_ = StallPhase::kTurning;
    HomingAction action;
    action.kind = HomingActionKind::kTurn;
    action.turn_rad = stall_turn_sign_ * options_.stall_turn_rad;
    action.reason = MoveReason::kStallTurn;
    action.alignment = alignment_;
    action.message = fmt::format("stall_turn: {:.0f} deg", action.turn_rad * 180 / M_PI);
    return action;
  }
  if (stall_phase_ == StallPhase::kTurning) {
    stall_phase_ = StallPhase::kDetouring;
    if (options_.detour_m > 0) return MoveAlong(0, options_.detour_m, MoveReason::kDetour);
  }
  const bool after_detour = stall_phase_ == StallPhase::kDetouring;
  stall_phase_ = StallPhase::kNone;
  // A homing step that ended without a stall clears the stall count (not the detour itself:
  // the robot may head straight back into the same wall).
  if (!after_detour) stalls_ = 0;

  // The view: too few features is a lost view (limit 2).
  AverageLandmarkVector alv;
  if (observation.signature != nullptr) alv = ComputeAlv(*observation.signature, options_.alv);
  if (!alv.valid(options_.alv)) {
    if (++lost_views_ > options_.max_lost_views) {
      return Finish(HomingActionKind::kFailed, HomingLimit::kLostView,
                    fmt::format("view lost {} times in a row ({} features, need {})", lost_views_,
                                alv.feature_count, options_.alv.min_features));
    }
    HomingAction action = previous_direction_odom_rad_
                              ? MoveAlong(*previous_direction_odom_rad_ - odometry_yaw_rad_, step_m_,
                                          MoveReason::kLostViewPrevious)
                              : RandomMove(MoveReason::kLostViewRandom);
    action.feature_count = alv.feature_count;
    return action;
  }
  lost_views_ = 0;

  const HomeVector vector = observation.home_vector ? *observation.home_vector
                                                    : ComputeHomeVector(alv, home_, observation.alignment);

  // Arrival criteria: a reversal of the home vector halves the step; a small step or a small vector
  // means home, if the localization check agrees.
  const bool zero_vector = vector.magnitude() <= options_.zero_magnitude;
  if (!zero_vector) {
    const double direction_odom = vector.direction_rad() + odometry_yaw_rad_;
    if (previous_direction_odom_rad_ &&
        std::abs(WrapAngle(direction_odom - *previous_direction_odom_rad_)) > options_.reversal_angle_rad) {
      step_m_ *= 0.5;
    }
    previous_direction_odom_rad_ = direction_odom;
  }
  if (step_m_ < options_.min_step_m || vector.magnitude() < options_.arrival_magnitude) {
    if (!arrival_check_ || arrival_check_(*observation.signature)) {
      HomingAction action = Finish(HomingActionKind::kArrived, HomingLimit::kNone,
                                   fmt::format("arrived after {} steps, path {:.2f} m, |home vector| {:.3f}",
                                               steps_, path_length_m_, vector.magnitude()));
      action.home_vector = vector;
      action.feature_count = alv.feature_count;
      final_ = action;
      return action;
    }
    step_m_ = options_.step_m;  // the localization check says "not here": keep homing
  }
  // ch. 4.1: equal ALVs away from home (the ALV point, the robot and home aligned) give no
  // direction; a small random move breaks the tie.
  if (zero_vector) {
    HomingAction action = RandomMove(MoveReason::kZeroVector);
    action.feature_count = alv.feature_count;
    return action;
  }
  HomingAction action = MoveAlong(vector.direction_rad(), step_m_, MoveReason::kHomeVector);
  action.home_vector = vector;
  action.feature_count = alv.feature_count;
  return action;
}

}  // namespace robotd::navigation
