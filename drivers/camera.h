#pragma once
// A camera: IIDC (libdc1394), V4L2, a file/directory replay, or the simulated world's camera.
// Implementations are thread-safe: Grab() from the scheduler while Health() is read elsewhere.
#include <optional>
#include <string>

#include "core/clock.h"
#include "drivers/device_health.h"
#include "drivers/frame.h"

namespace robotd::drivers {

struct CameraInfo {
  int width_px = 0;
  int height_px = 0;
  double rate_hz = 0;          // nominal frame rate
  double focal_length_px = 0;  // 0 when unknown (uncalibrated)
};

class Camera {
 public:
  virtual ~Camera() = default;
  // The config name of the driver ("sim", "iidc", "v4l2", "file", ...).
  virtual std::string Kind() const = 0;
  // Connects and starts streaming; throws DriverError.
  virtual void Open() = 0;
  virtual void Close() = 0;
  // Waits at most `timeout` for a frame newer than the last one returned (older ones are
  // dropped, never queued); nullopt on timeout. Throws DriverError when the device failed.
  virtual std::optional<Frame> Grab(Seconds timeout) = 0;
  virtual CameraInfo Info() const = 0;
  virtual DeviceHealth Health() const = 0;
};

}  // namespace robotd::drivers
