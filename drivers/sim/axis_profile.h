#pragma once
// The motion of one actuated axis (PTU pan or tilt) under a trapezoidal velocity profile:
// constant acceleration, cruise at the slew speed, constant deceleration (deceleration equals
// acceleration, as the PTU-46 firmware does). Plans from any start position and velocity, so a
// new target may arrive mid-move. Pure value type; times in seconds on the simulation clock.
#include <vector>

namespace robotd::drivers::sim {

class AxisProfile {
 public:
  // At rest at `position` from any time on.
  explicit AxisProfile(double position = 0);
  // From (position, velocity) at `start_s` to rest at `target`, never faster than `speed` and
  // accelerating at `acceleration` (both > 0). Overshooting starts are handled by braking first.
  static AxisProfile Plan(double start_s, double position, double velocity, double target, double speed,
                          double acceleration);
  // Braking to rest as fast as `acceleration` allows from the state at `start_s`.
  AxisProfile Halted(double start_s, double acceleration) const;

  double Position(double t_s) const;
  double Velocity(double t_s) const;
  double Target() const { return target_; }
  // When the axis comes to rest (the start time for a move of zero length).
  double EndTime() const { return end_s_; }

 private:
  struct Phase {
    double start_s, position, velocity, acceleration;
  };
  const Phase* PhaseAt(double t_s) const;
  std::vector<Phase> phases_;
  double target_;
  double end_s_ = 0;
};

}  // namespace robotd::drivers::sim
