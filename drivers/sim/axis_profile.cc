#include "drivers/sim/axis_profile.h"

#include <algorithm>
#include <cassert>
#include <cmath>

namespace robotd::drivers::sim {

AxisProfile::AxisProfile(double position) : target_(position) {}

AxisProfile AxisProfile::Plan(double start_s, double position, double velocity, double target, double speed,
                              double acceleration) {
  assert(speed > 0 && acceleration > 0);
  AxisProfile profile(target);
  double t = start_s, p = position, v = std::clamp(velocity, -speed, speed);
  auto add = [&](double duration, double accel) {
    if (duration <= 0) return;
    profile.phases_.push_back({t, p, v, accel});
    p += v * duration + 0.5 * accel * duration * duration;
    v += accel * duration;
    t += duration;
  };
  double distance = target - p;
  double direction = distance >= 0 ? 1.0 : -1.0;
  const double stopping = v * v / (2 * acceleration);
  // Moving away from the target, or too fast to stop before it: brake to rest first.
  if (v * direction < 0 || stopping > std::abs(distance) + 1e-12) {
    add(std::abs(v) / acceleration, v > 0 ? -acceleration : acceleration);
    v = 0;
    distance = target - p;
    direction = distance >= 0 ? 1.0 : -1.0;
  }
  const double along = std::abs(v), remaining = std::abs(distance);
  // Peak speed of a triangle profile that ends at rest exactly at the target; cruise if too fast.
  double peak = std::sqrt((2 * acceleration * remaining + along * along) / 2);
  double cruise = 0;
  if (peak > speed) {
    peak = speed;
    cruise = (remaining - (peak * peak - along * along) / (2 * acceleration) - peak * peak / (2 * acceleration)) / peak;
  }
  add((peak - along) / acceleration, direction * acceleration);
  add(cruise, 0);
  add(peak / acceleration, -direction * acceleration);
  profile.end_s_ = t;
  return profile;
}

AxisProfile AxisProfile::Halted(double start_s, double acceleration) const {
  const double p = Position(start_s), v = Velocity(start_s);
  const double stop_at = p + (v >= 0 ? 1 : -1) * v * v / (2 * acceleration);
  return Plan(start_s, p, v, stop_at, std::max(std::abs(v), 1e-9), acceleration);
}

const AxisProfile::Phase* AxisProfile::PhaseAt(double t_s) const {
  if (phases_.empty() || t_s >= end_s_ || t_s < phases_.front().start_s) return nullptr;
  const Phase* phase = &phases_.front();
  for (const Phase& candidate : phases_) {
    if (candidate.start_s <= t_s) phase = &candidate;
  }
  return phase;
}

double AxisProfile::Position(double t_s) const {
  const Phase* phase = PhaseAt(t_s);
  if (phase == nullptr) return t_s < end_s_ && !phases_.empty() ? phases_.front().position : target_;
  const double dt = t_s - phase->start_s;
  return phase->position + phase->velocity * dt + 0.5 * phase->acceleration * dt * dt;
}

double AxisProfile::Velocity(double t_s) const {
  const Phase* phase = PhaseAt(t_s);
  if (phase == nullptr) return t_s < end_s_ && !phases_.empty() ? phases_.front().velocity : 0.0;
  return phase->velocity + phase->acceleration * (t_s - phase->start_s);
}

}  // namespace robotd::drivers::sim
