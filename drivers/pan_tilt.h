#pragma once
// A pan-tilt unit: the Directed Perception PTU-46-70 over serial, or the simulated one.
// Implementations are thread-safe.
#include <string>

#include "core/clock.h"
#include "drivers/device.h"
#include "drivers/frame.h"

namespace robotd::drivers {

struct PanTiltLimits {
  double pan_min_rad = 0, pan_max_rad = 0;
  double tilt_min_rad = 0, tilt_max_rad = 0;
  double pan_resolution_rad = 0, tilt_resolution_rad = 0;  // one motor step
  double max_pan_speed_rad_s = 0, max_tilt_speed_rad_s = 0;
};

class PanTilt : public Device {
 public:
  using Device::Device;
  // Queried from the unit at Open (never hard-coded).
  virtual PanTiltLimits Limits() const = 0;
  // Starts an absolute move; throws DriverError when the target is outside the limits.
  virtual void MoveTo(PanTiltPose target) = 0;
  // Blocks until the last move completed or `timeout` passed; false on timeout.
  virtual bool AwaitCompletion(Seconds timeout) = 0;
  virtual PanTiltPose Position() = 0;
  virtual void Halt() = 0;
};

}  // namespace robotd::drivers
