#pragma once
// A camera: IIDC (libdc1394), V4L2, a file/directory replay, or the simulated world's camera.
// Implementations are thread-safe: Grab() from the scheduler while Health() is read elsewhere.
#include <optional>
#include <string>

#include "core/clock.h"
#include "drivers/device.h"
#include "drivers/frame.h"

namespace robotd::drivers {

struct CameraInfo {
  int width_px = 0;
  int height_px = 0;
  double rate_hz = 0;          // nominal frame rate
  double focal_length_px = 0;  // 0 when unknown (uncalibrated)
};

// Open() connects and starts streaming; it throws DriverError when the camera is not there (the
// IIDC and V4L2 drivers then keep trying in Grab).
class Camera : public Device {
 public:
  using Device::Device;
  // Waits at most `timeout` for a frame newer than the last one returned (older ones are
  // dropped, never queued); nullopt on timeout. Throws DriverError when the device failed.
  virtual std::optional<Frame> Grab(Seconds timeout) = 0;
  virtual CameraInfo Info() const = 0;
};

}  // namespace robotd::drivers
