#include "navigation/base_motion.h"

#include <algorithm>
#include <cmath>

#include "core/options_check.h"
#include "navigation/place_signature.h"

namespace robotd::navigation {

void BaseMotionOptions::Check() const {
  OptionsCheck check("BaseMotionOptions");
  check.InRange("linear_speed_mps", linear_speed_mps, 0.01, 2.0);
  check.InRange("angular_speed_radps", angular_speed_radps, 0.05, 6.0);
  check.Positive("slow_down_m", slow_down_m);
  check.Positive("slow_down_rad", slow_down_rad);
  check.InRange("min_linear_speed_mps", min_linear_speed_mps, 0.001, linear_speed_mps);
  check.InRange("min_angular_speed_radps", min_angular_speed_radps, 0.001, angular_speed_radps);
  check.Positive("position_tolerance_m", position_tolerance_m);
  check.Positive("angle_tolerance_rad", angle_tolerance_rad);
  check.Positive("stall_progress_m", stall_progress_m);
  check.Positive("stall_time_s", stall_time_s);
  check.AtLeast("timeout_factor", timeout_factor, 1);
}

std::string_view MotionStatusName(MotionStatus status) {
  switch (status) {
    case MotionStatus::kRunning: return "running";
    case MotionStatus::kDone: return "done";
    case MotionStatus::kStalled: return "stalled";
    case MotionStatus::kTimedOut: return "timed_out";
  }
  return "?";
}

BaseMotion::BaseMotion(double turn_rad, double distance_m, const BaseMotionOptions& options)
    : turn_rad_(WrapAngle(turn_rad)), distance_m_(distance_m), options_(options) {
  options_.Check();
  if (!std::isfinite(turn_rad) || !std::isfinite(distance_m)) {
    throw std::invalid_argument("BaseMotion: turn and distance must be finite");
  }
}

VelocitySetpoint BaseMotion::Finish(MotionStatus status) {
  status_ = status;
  return {};
}

VelocitySetpoint BaseMotion::Step(const drivers::BaseState& state, double now_s) {
  if (status_ != MotionStatus::kRunning) return {};
  if (!started_) {
    started_ = true;
    start_ = drive_start_ = state.odometry;
    start_s_ = progress_check_s_ = now_s;
    const double nominal_s = std::abs(turn_rad_) / options_.angular_speed_radps +
                             std::abs(distance_m_) / options_.linear_speed_mps;
    deadline_s_ = now_s + options_.timeout_factor * nominal_s + 2.0;
  }
  if (now_s > deadline_s_) return Finish(MotionStatus::kTimedOut);
  turned_rad_ = WrapAngle(state.odometry.theta_rad - start_.theta_rad);
  if (turning_) {
    const double remaining = WrapAngle(turn_rad_ - turned_rad_);
    if (std::abs(remaining) > options_.angle_tolerance_rad) {
      const double speed = std::clamp(options_.angular_speed_radps * std::abs(remaining) / options_.slow_down_rad,
                                      options_.min_angular_speed_radps, options_.angular_speed_radps);
      return {0, std::copysign(speed, remaining)};
    }
    turning_ = false;
    drive_start_ = state.odometry;
    progress_check_s_ = now_s;
    progress_check_m_ = 0;
  }
  // Signed progress along the heading the drive started with.
  const double dx = state.odometry.x_m - drive_start_.x_m, dy = state.odometry.y_m - drive_start_.y_m;
  driven_m_ = dx * std::cos(drive_start_.theta_rad) + dy * std::sin(drive_start_.theta_rad);
  const double remaining = distance_m_ - driven_m_;
  if (std::abs(remaining) <= options_.position_tolerance_m || remaining * distance_m_ < 0) {
    return Finish(MotionStatus::kDone);
  }
  if (state.stalled) return Finish(MotionStatus::kStalled);
  if (now_s - progress_check_s_ >= options_.stall_time_s) {
    if (std::abs(driven_m_ - progress_check_m_) < options_.stall_progress_m) return Finish(MotionStatus::kStalled);
    progress_check_s_ = now_s;
    progress_check_m_ = driven_m_;
  }
  const double speed = std::clamp(options_.linear_speed_mps * std::abs(remaining) / options_.slow_down_m,
                                  options_.min_linear_speed_mps, options_.linear_speed_mps);
  return {std::copysign(speed, remaining), 0};
}

}  // namespace robotd::navigation
