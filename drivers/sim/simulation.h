#pragma once
// The truth of one simulated world at the present simulated time: where the robot really is,
// what its wheels and odometry did, where the PTU really points. The sim drivers (camera, PTU,
// base, heading) of one DriverSet share one Simulation and its clock; each is a thin adapter from
// its interface to this. Time advances lazily: every query first integrates the base up to the
// clock's now in small steps (so collisions and odometry noise do not depend on who asks when).
// Thread-safe.
#include <cstdint>
#include <memory>
#include <mutex>
#include <random>

#include "core/clock.h"
#include "drivers/base.h"
#include "drivers/frame.h"
#include "drivers/pan_tilt.h"
#include "drivers/sim/axis_profile.h"
#include "drivers/sim/camera_mount.h"
#include "drivers/sim/world.h"

namespace robotd::drivers::sim {

struct SimBaseOptions {
  double radius_m = 0.30;  // collision circle; Pioneer 2-AT body 626 x 505 mm (docs/hardware.md, P2OS)
  double body_height_m = 0.5;          // obstacles starting below this height stop the robot
  double max_linear_mps = 1.2;         // P2-AT MaxVelocity 1200 mm/s (docs/hardware.md, P2OS)
  double max_angular_radps = 5.236;    // P2-AT MaxRVelocity 300 deg/s (docs/hardware.md, P2OS)
  double linear_accel_mps2 = 0.5;      // velocity ramps reach a setpoint in a fraction of a second (chosen)
  double angular_accel_radps2 = 1.745; // 100 deg/s^2 (chosen, same order as the ROS p2os defaults)
  double odometry_noise_m_per_sqrt_m = 0.01;     // std. dev. of the distance error after 1 m of travel
  double odometry_noise_rad_per_sqrt_m = 0.005;  // heading drift per sqrt(metre) travelled
  double odometry_noise_rad_per_sqrt_rad = 0.01; // heading error per sqrt(radian) turned
  double wheel_slip = 0.01;            // fraction of wheel travel lost to slip: odometry over-reads by this much
  double step_s = 0.01;                // integration step of simulated time
  double battery_v = 12.8;             // reported battery voltage (three 12 V lead-acid cells, full)
  uint64_t seed = 1;                   // odometry noise
  // Throws std::invalid_argument naming the field (core/options_check.h).
  void Check() const;
};

// The PTU-46 as the manual describes it (docs/hardware.md, PTU-46): positions are integer steps of
// 185.1428 arc-seconds; limits are the unit's reset values. The PTU-46-70's resolution and speed
// are uncertain (docs/hardware.md flags them), which is why a real driver queries them at Open.
struct SimPanTiltOptions {
  double pan_resolution_arcsec = 185.1428;   // PR
  double tilt_resolution_arcsec = 185.1428;  // TR
  int pan_min_steps = -3090, pan_max_steps = 3090;  // PN / PX: +-158.9 deg
  int tilt_min_steps = -907, tilt_max_steps = 604;  // TN / TX: -46.6 .. +31.1 deg
  double speed_steps_s = 1000;         // slew speed of moves; D46 default base speed PB (about 51 deg/s)
  double acceleration_steps_s2 = 2000; // PA example value (about 103 deg/s^2)
  double settle_time_s = 0.15;         // mechanical ringing after a move stops (chosen)
  double settle_amplitude_rad = 0.0017;// initial amplitude of the ringing (about 0.1 deg, chosen)
  // Throws std::invalid_argument naming the field (core/options_check.h).
  void Check() const;
};

struct SimulationOptions {
  CameraMount mount;
  SimBaseOptions base;
  SimPanTiltOptions pan_tilt;
  Pose2D start_pose;                   // true pose at construction
  // Throws std::invalid_argument naming the field (core/options_check.h).
  void Check() const;
};

// What the camera needs of one exposure.
struct ExposureState {
  CameraPose start, middle, end;       // camera pose at the start, middle and end of the exposure
  PanTiltPose reported_ptu;            // what the PTU reports (whole steps) at the middle
  Lighting lighting;
};

class Simulation {
 public:
  Simulation(std::shared_ptr<const World> world, std::shared_ptr<Clock> clock, SimulationOptions options);

  const World& world() const { return *world_; }
  const std::shared_ptr<const World>& world_ptr() const { return world_; }
  const std::shared_ptr<Clock>& clock() const { return clock_; }
  const SimulationOptions& options() const { return options_; }

  // ---- base
  // Clamped to the base's limits; reached with its accelerations.
  void SetBaseVelocity(double linear_mps, double angular_radps);
  BaseState BaseStateNow();
  // Where the robot really is (ground truth, for tests and evaluation).
  Pose2D TrueBasePose();
  // Moves the robot without driving (tests, `sim` tools); stops it. Odometry is not told.
  void PlaceBase(Pose2D pose);
  void ResetOdometry();
  // The odometry now reads `pose` (after a PlaceBase, so that it agrees with the truth again).
  void SetOdometry(Pose2D pose);

  // ---- pan-tilt
  PanTiltLimits PanTiltLimitsNow() const;
  // False when the target is outside the limits (nothing moves then).
  bool MovePanTilt(PanTiltPose target);
  void HaltPanTilt();
  // What the unit reports: the commanded-profile position in whole steps.
  PanTiltPose ReportedPanTilt();
  // When the last commanded move will have stopped and stopped ringing.
  Seconds PanTiltSettledAt();

  // ---- camera and light
  ExposureState Exposure(Seconds middle, Seconds duration);
  void SetLighting(const Lighting& lighting);

  Seconds Now() const { return clock_->Now(); }

 private:
  struct Axis {
    AxisProfile profile;
    double resolution_rad = 0, min_rad = 0, max_rad = 0, speed = 0, acceleration = 0;
    double ringing_amplitude = 0;  // of the move that ends at profile.EndTime()
  };
  void AdvanceTo(double t_s);
  void Step(double dt_s);
  double TrueAxis(const Axis& axis, double t_s) const;  // profile + ringing
  Pose2D ExtrapolatedPose(double t_s) const;
  CameraPose CameraAt(double t_s) const;

  std::shared_ptr<const World> world_;
  std::shared_ptr<Clock> clock_;
  SimulationOptions options_;

  mutable std::mutex mutex_;
  double now_s_;                       // simulated time the base state refers to
  Pose2D true_pose_;
  Pose2D odometry_;
  double command_linear_ = 0, command_angular_ = 0;
  double linear_ = 0, angular_ = 0;    // actual wheel speeds (after ramps)
  bool stalled_ = false;
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
  Axis pan_, tilt_;
  Lighting lighting_;
};

}  // namespace robotd::drivers::sim
