#pragma once
// Relative moves of a differential-drive base from velocity setpoints and odometry: "turn in place
// by this angle, then drive this far" (the actions of ALV homing, ch. 4, and the odometric approach
// between map nodes), as a step-wise controller. No threads and no clock of its own: the caller
// reads the base state, asks Step() for the setpoint and sends it, every few tens of milliseconds.
// Stops on completion, on a stall (the base reports one, or odometry shows no progress while
// driving) and on a timeout.
#include <cmath>
#include <string_view>

#include "drivers/base.h"

namespace robotd::navigation {

struct BaseMotionOptions {
  // Pioneer 2-AT cruise values well below its limits (1.2 m/s, 300 deg/s), slow enough that the
  // P2OS 100 ms command cycle overshoots by at most a centimetre or a degree.
  double linear_speed_mps = 0.3;
  double angular_speed_radps = 45.0 * M_PI / 180.0;
  // Below these remaining errors the setpoint is scaled down in proportion (no overshoot).
  double slow_down_m = 0.12;
  double slow_down_rad = 0.3;
  double min_linear_speed_mps = 0.04;  // the slowest crawl near the end (static friction)
  double min_angular_speed_radps = 0.12;
  double position_tolerance_m = 0.01;   // done within this of the distance
  double angle_tolerance_rad = 0.01;    // done within this of the turn (about 0.6 degrees)
  // No forward progress of this much over `stall_time_s` while driving counts as a stall
  // (a wall without a stall bit, wheels spinning on the spot).
  double stall_progress_m = 0.01;
  double stall_time_s = 1.0;
  // A move slower than this factor times its nominal duration (plus 2 s) is given up.
  double timeout_factor = 4;

  void Check() const;  // throws std::invalid_argument naming the field
};

enum class MotionStatus { kRunning, kDone, kStalled, kTimedOut };
std::string_view MotionStatusName(MotionStatus status);  // "running", "done", "stalled", "timed_out"

struct VelocitySetpoint {
  double linear_mps = 0;
  double angular_radps = 0;
};

class BaseMotion {
 public:
  // Turn by `turn_rad` (counter-clockwise), then drive `distance_m` (negative: backwards), from
  // the pose the first Step() sees.
  BaseMotion(double turn_rad, double distance_m, const BaseMotionOptions& options = {});

  // `state` is the base's latest reading, `now_s` any monotonic time in seconds. Returns the
  // setpoint to send; zero once status() is no longer kRunning.
  VelocitySetpoint Step(const drivers::BaseState& state, double now_s);
  MotionStatus status() const { return status_; }
  // Distance driven and angle turned so far, from odometry.
  double driven_m() const { return driven_m_; }
  double turned_rad() const { return turned_rad_; }

 private:
  VelocitySetpoint Finish(MotionStatus status);

  double turn_rad_, distance_m_;
  BaseMotionOptions options_;
  MotionStatus status_ = MotionStatus::kRunning;
  bool started_ = false, turning_ = true;
  drivers::Pose2D start_, drive_start_;
  double start_s_ = 0, deadline_s_ = 0;
  double driven_m_ = 0, turned_rad_ = 0;
  double progress_check_s_ = 0, progress_check_m_ = 0;
};

}  // namespace robotd::navigation
