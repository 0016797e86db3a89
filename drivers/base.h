#pragma once
// A mobile base: the Pioneer 2-AT over P2OS/ARCOS, or the simulated one. Thread-safe.
#include <string>

#include "core/clock.h"
#include "drivers/device.h"

namespace robotd::drivers {

struct Pose2D {
  double x_m = 0;
  double y_m = 0;
  double theta_rad = 0;  // counter-clockwise from the x axis
};

struct BaseState {
  Pose2D odometry;           // dead-reckoned pose since Open
  double linear_mps = 0;     // measured forward speed
  double angular_radps = 0;  // measured turn rate
  bool stalled = false;      // a wheel stalled (hit something)
  bool motors_enabled = false;
  double battery_v = 0;
  Seconds timestamp{0};
};

// Close() stops the robot, then disconnects.
class Base : public Device {
 public:
  using Device::Device;
  // Forward speed and turn rate setpoint; the driver keeps the link alive while it holds.
  virtual void SetVelocity(double linear_mps, double angular_radps) = 0;
  virtual void Stop() = 0;
  virtual BaseState State() = 0;
};

}  // namespace robotd::drivers
