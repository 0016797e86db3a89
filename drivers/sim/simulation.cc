#include "drivers/sim/simulation.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "core/options_check.h"

namespace robotd::drivers::sim {
namespace {

constexpr double kArcsecToRad = std::numbers::pi / (180.0 * 3600.0);
constexpr double kRingingHz = 10;  // about 1.5 periods within the default settle time

double Approach(double value, double target, double max_change) {
  return value + std::clamp(target - value, -max_change, max_change);
}

// Unicycle motion by distance ds along an arc turning dtheta (midpoint rule: exact to third order).
Pose2D Advance(const Pose2D& pose, double ds, double dtheta) {
  const double heading = pose.theta_rad + dtheta / 2;
  return {pose.x_m + ds * std::cos(heading), pose.y_m + ds * std::sin(heading), pose.theta_rad + dtheta};
}

double Quantize(double value, double step) { return std::round(value / step) * step; }

}  // namespace

void SimBaseOptions::Check() const {
  OptionsCheck("SimBaseOptions")
      .InRange("radius_m", radius_m, 0.05, 2)
      .InRange("body_height_m", body_height_m, 0.05, 3)
      .InRange("max_linear_mps", max_linear_mps, 0.01, 5)
      .InRange("max_angular_radps", max_angular_radps, 1 * kDegree, 1000 * kDegree)
      .InRange("linear_accel_mps2", linear_accel_mps2, 0.01, 20)
      .InRange("angular_accel_radps2", angular_accel_radps2, 1 * kDegree, 5000 * kDegree)
      .InRange("odometry_noise_m_per_sqrt_m", odometry_noise_m_per_sqrt_m, 0, 1)
      .InRange("odometry_noise_rad_per_sqrt_m", odometry_noise_rad_per_sqrt_m, 0, 45 * kDegree)
      .InRange("odometry_noise_rad_per_sqrt_rad", odometry_noise_rad_per_sqrt_rad, 0, 10 * std::sqrt(kDegree))
      .InRange("wheel_slip", wheel_slip, 0, 0.5)
      .InRange("step_s", step_s, 1e-5, 1)
      .AtLeast("battery_v", battery_v, 0);
}

void SimPanTiltOptions::Check() const {
  const OptionsCheck check("SimPanTiltOptions");
  check.InRange("pan_resolution_arcsec", pan_resolution_arcsec, 1, 3600)
      .InRange("tilt_resolution_arcsec", tilt_resolution_arcsec, 1, 3600)
      .InRange("pan_min_steps", pan_min_steps, -1000000, 0)
      .InRange("pan_max_steps", pan_max_steps, 1, 1000000)
      .InRange("tilt_min_steps", tilt_min_steps, -1000000, 0)
      .InRange("tilt_max_steps", tilt_max_steps, 1, 1000000)
      .InRange("speed_steps_s", speed_steps_s, 1, 100000)
      .InRange("acceleration_steps_s2", acceleration_steps_s2, 1, 1000000)
      .InRange("settle_time_s", settle_time_s, 0, 5)
      .InRange("settle_amplitude_rad", settle_amplitude_rad, 0, 5 * kDegree);
}

void SimulationOptions::Check() const {
  base.Check();
  pan_tilt.Check();
  OptionsCheck("SimulationOptions")
      .InRange("mount.optical_forward_m", mount.optical_forward_m, -1, 1)
      .InRange("mount.optical_up_m", mount.optical_up_m, -1, 1);
}

Simulation::Simulation(std::shared_ptr<const World> world, std::shared_ptr<Clock> clock, SimulationOptions options)
    : world_(std::move(world)), clock_(std::move(clock)), options_(options), rng_(options.base.seed) {
  if (!world_ || !clock_) throw std::invalid_argument("Simulation needs a world and a clock");
  options_.Check();
  const SimPanTiltOptions& ptu = options_.pan_tilt;
  auto make_axis = [&](double resolution_arcsec, int min_steps, int max_steps) {
    Axis axis;
    axis.resolution_rad = resolution_arcsec * kArcsecToRad;
    axis.min_rad = min_steps * axis.resolution_rad;
    axis.max_rad = max_steps * axis.resolution_rad;
    axis.speed = ptu.speed_steps_s * axis.resolution_rad;
    axis.acceleration = ptu.acceleration_steps_s2 * axis.resolution_rad;
    return axis;
  };
  pan_ = make_axis(ptu.pan_resolution_arcsec, ptu.pan_min_steps, ptu.pan_max_steps);
  tilt_ = make_axis(ptu.tilt_resolution_arcsec, ptu.tilt_min_steps, ptu.tilt_max_steps);
  now_s_ = clock_->Now().count();
  true_pose_ = options_.start_pose;
  lighting_ = world_->lighting;
}

void Simulation::Step(double dt) {
  const SimBaseOptions& base = options_.base;
  linear_ = Approach(linear_, command_linear_, base.linear_accel_mps2 * dt);
  angular_ = Approach(angular_, command_angular_, base.angular_accel_radps2 * dt);
  double wheel_ds = linear_ * dt;
  const double wheel_dtheta = angular_ * dt;
  // Slip: the ground moves less than the wheels say.
  const double true_ds = wheel_ds * (1 - base.wheel_slip), true_dtheta = wheel_dtheta * (1 - base.wheel_slip);
  Pose2D next = Advance(true_pose_, true_ds, true_dtheta);
  bool blocked = false;
  if (true_ds != 0) {
    const double clearance = ClearanceM(*world_, {next.x_m, next.y_m}, base.body_height_m);
    // Moves that get closer than the body radius stop; moving away from contact is allowed.
    if (clearance < base.radius_m &&
        clearance < ClearanceM(*world_, {true_pose_.x_m, true_pose_.y_m}, base.body_height_m)) {
      blocked = true;
      next = Advance(true_pose_, 0, true_dtheta);
      wheel_ds = 0;  // stalled wheels do not turn, so the encoders do not count
      linear_ = 0;
    }
  }
  stalled_ = blocked;
  true_pose_ = next;
  // Dead reckoning from the wheels, with noise that grows with distance and turning.
  const double distance_sigma = base.odometry_noise_m_per_sqrt_m * std::sqrt(std::abs(wheel_ds));
  const double heading_sigma = std::sqrt(std::pow(base.odometry_noise_rad_per_sqrt_m, 2) * std::abs(wheel_ds) +
                                         std::pow(base.odometry_noise_rad_per_sqrt_rad, 2) * std::abs(wheel_dtheta));
  const double odo_ds = wheel_ds + (distance_sigma > 0 ? distance_sigma * normal_(rng_) : 0.0);
  const double odo_dtheta = wheel_dtheta + (heading_sigma > 0 ? heading_sigma * normal_(rng_) : 0.0);
  odometry_ = Advance(odometry_, odo_ds, odo_dtheta);
}

void Simulation::AdvanceTo(double t_s) {
  if (t_s <= now_s_) return;
  if (linear_ == 0 && angular_ == 0 && command_linear_ == 0 && command_angular_ == 0) {
    now_s_ = t_s;  // at rest: nothing to integrate
    stalled_ = false;
    return;
  }
  // Steps shorter than a nanosecond (rounding of the clock) would only blur the stall flag.
  while (t_s - now_s_ > 1e-9) {
    const double dt = std::min(options_.base.step_s, t_s - now_s_);
    Step(dt);
    now_s_ += dt;
  }
  now_s_ = std::max(now_s_, t_s);
}

void Simulation::SetBaseVelocity(double linear_mps, double angular_radps) {
  if (!std::isfinite(linear_mps) || !std::isfinite(angular_radps)) throw std::invalid_argument("velocity must be finite");
  std::lock_guard lock(mutex_);
  AdvanceTo(clock_->Now().count());
  command_linear_ = std::clamp(linear_mps, -options_.base.max_linear_mps, options_.base.max_linear_mps);
  command_angular_ = std::clamp(angular_radps, -options_.base.max_angular_radps, options_.base.max_angular_radps);
}

BaseState Simulation::BaseStateNow() {
  std::lock_guard lock(mutex_);
  AdvanceTo(clock_->Now().count());
  BaseState state;
  state.odometry = odometry_;
  state.linear_mps = linear_;
  state.angular_radps = angular_;
  state.stalled = stalled_;
  state.battery_v = options_.base.battery_v;
  state.timestamp = Seconds(now_s_);
  return state;
}

Pose2D Simulation::TrueBasePose() {
  std::lock_guard lock(mutex_);
  AdvanceTo(clock_->Now().count());
  return true_pose_;
}

void Simulation::PlaceBase(Pose2D pose) {
  std::lock_guard lock(mutex_);
  AdvanceTo(clock_->Now().count());
  true_pose_ = pose;
  command_linear_ = command_angular_ = linear_ = angular_ = 0;
  stalled_ = false;
}

void Simulation::ResetOdometry() { SetOdometry({}); }

void Simulation::SetOdometry(Pose2D pose) {
  std::lock_guard lock(mutex_);
  AdvanceTo(clock_->Now().count());
  odometry_ = pose;
}

PanTiltLimits Simulation::PanTiltLimitsNow() const {
  PanTiltLimits limits;
  limits.pan_min_rad = pan_.min_rad, limits.pan_max_rad = pan_.max_rad;
  limits.tilt_min_rad = tilt_.min_rad, limits.tilt_max_rad = tilt_.max_rad;
  limits.pan_resolution_rad = pan_.resolution_rad, limits.tilt_resolution_rad = tilt_.resolution_rad;
  // The speed moves actually use (the configured slew speed), so callers can predict sweep times.
  limits.max_pan_speed_rad_s = pan_.speed, limits.max_tilt_speed_rad_s = tilt_.speed;
  return limits;
}

bool Simulation::MovePanTilt(PanTiltPose target) {
  auto inside = [](const Axis& axis, double value) {
    return value >= axis.min_rad - axis.resolution_rad / 2 && value <= axis.max_rad + axis.resolution_rad / 2;
  };
  if (!std::isfinite(target.pan_rad) || !std::isfinite(target.tilt_rad) || !inside(pan_, target.pan_rad) ||
      !inside(tilt_, target.tilt_rad)) {
    return false;
  }
  std::lock_guard lock(mutex_);
  const double now = std::max(now_s_, clock_->Now().count());
  for (auto [axis, goal] : {std::pair{&pan_, target.pan_rad}, std::pair{&tilt_, target.tilt_rad}}) {
    const double steps_target = std::clamp(Quantize(goal, axis->resolution_rad), axis->min_rad, axis->max_rad);
    const double position = axis->profile.Position(now), velocity = axis->profile.Velocity(now);
    const double distance = steps_target - position;
    axis->profile = AxisProfile::Plan(now, position, velocity, steps_target, axis->speed, axis->acceleration);
    if (std::abs(distance) >= axis->resolution_rad / 2 || velocity != 0) {
      axis->ringing_amplitude = (distance >= 0 ? 1 : -1) * options_.pan_tilt.settle_amplitude_rad;
    }
  }
  return true;
}

void Simulation::HaltPanTilt() {
  std::lock_guard lock(mutex_);
  const double now = std::max(now_s_, clock_->Now().count());
  for (Axis* axis : {&pan_, &tilt_}) {
    if (axis->profile.Velocity(now) != 0) axis->profile = axis->profile.Halted(now, axis->acceleration);
  }
}

PanTiltPose Simulation::ReportedPanTilt() {
  std::lock_guard lock(mutex_);
  const double now = clock_->Now().count();
  return {Quantize(pan_.profile.Position(now), pan_.resolution_rad), Quantize(tilt_.profile.Position(now), tilt_.resolution_rad)};
}

Seconds Simulation::PanTiltSettledAt() {
  std::lock_guard lock(mutex_);
  double settled = 0;
  for (const Axis* axis : {&pan_, &tilt_}) {
    settled = std::max(settled, axis->profile.EndTime() + (axis->ringing_amplitude != 0 ? options_.pan_tilt.settle_time_s : 0));
  }
  return Seconds(settled);
}

double Simulation::TrueAxis(const Axis& axis, double t_s) const {
  // Steppers sit on whole steps; the mount rings for a moment after the motion stops.
  double value = Quantize(axis.profile.Position(t_s), axis.resolution_rad);
  const double since_stop = t_s - axis.profile.EndTime();
  const double settle = options_.pan_tilt.settle_time_s;
  if (axis.ringing_amplitude != 0 && since_stop >= 0 && since_stop < settle) {
    value += axis.ringing_amplitude * std::exp(-3 * since_stop / settle) * std::sin(2 * std::numbers::pi * kRingingHz * since_stop);
  }
  return value;
}

Pose2D Simulation::ExtrapolatedPose(double t_s) const {
  const double dt = t_s - now_s_;
  const double slip = 1 - options_.base.wheel_slip;
  return Advance(true_pose_, linear_ * slip * dt, angular_ * slip * dt);
}

CameraPose Simulation::CameraAt(double t_s) const {
  return CameraPoseFor(ExtrapolatedPose(t_s), {TrueAxis(pan_, t_s), TrueAxis(tilt_, t_s)}, options_.mount);
}

ExposureState Simulation::Exposure(Seconds middle, Seconds duration) {
  std::lock_guard lock(mutex_);
  const double mid = middle.count(), half = std::max(0.0, duration.count()) / 2;
  AdvanceTo(mid);
  ExposureState state;
  state.start = CameraAt(mid - half);
  state.middle = CameraAt(mid);
  state.end = CameraAt(mid + half);
  state.reported_ptu = {Quantize(pan_.profile.Position(mid), pan_.resolution_rad),
                        Quantize(tilt_.profile.Position(mid), tilt_.resolution_rad)};
  state.lighting = lighting_;
  return state;
}

void Simulation::SetLighting(const Lighting& lighting) {
  std::lock_guard lock(mutex_);
  lighting_ = lighting;
}

}  // namespace robotd::drivers::sim
