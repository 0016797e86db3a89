#pragma once
// Where panorama acquisition gets its shots: "the first frame exposed after time t" (a shot taken
// once the pan-tilt unit has settled). The daemon implements it over its camera thread's
// mailbox; CameraFrameSource below grabs from a camera directly (tests, offline tools).
#include <optional>

#include "core/clock.h"
#include "drivers/camera.h"
#include "drivers/frame.h"

namespace robotd::navigation {

class FrameSource {
 public:
  virtual ~FrameSource() = default;
  // The first frame whose exposure time is after `after`, waiting at most `timeout` (on the
  // source's clock); nullopt on timeout. Throws drivers::DriverError when the camera failed.
  virtual std::optional<drivers::Frame> FrameExposedAfter(Seconds after, Seconds timeout) = 0;
};

// Grabs from `camera` until a frame's timestamp is after `after`. `clock` is the camera's clock
// (the driver set's), which bounds the wait. Not thread-safe: the only caller of camera.Grab().
class CameraFrameSource final : public FrameSource {
 public:
  CameraFrameSource(drivers::Camera& camera, const Clock& clock) : camera_(camera), clock_(clock) {}
  std::optional<drivers::Frame> FrameExposedAfter(Seconds after, Seconds timeout) override;

 private:
  drivers::Camera& camera_;
  const Clock& clock_;
};

}  // namespace robotd::navigation
