#include "navigation/frame_source.h"

namespace robotd::navigation {

std::optional<drivers::Frame> CameraFrameSource::FrameExposedAfter(Seconds after, Seconds timeout) {
  const Seconds deadline = clock_.Now() + timeout;
  while (true) {
    const Seconds remaining = deadline - clock_.Now();
    if (remaining <= Seconds(0)) return std::nullopt;
    std::optional<drivers::Frame> frame = camera_.Grab(remaining);
    if (frame && frame->timestamp > after) return frame;
  }
}

}  // namespace robotd::navigation
