#pragma once
#include <cstdint>
#include <optional>

#include <opencv2/core.hpp>

#include "core/clock.h"
#include "drivers/base.h"

namespace robotd::drivers {

struct PanTiltPose {
  double pan_rad = 0;   // positive to the left (counter-clockwise seen from above)
  double tilt_rad = 0;  // positive up
};

// One camera image and what was true when it was exposed.
struct Frame {
  cv::Mat image;                                // CV_8UC3 BGR or CV_8UC1 gray
  Seconds timestamp{0};                         // exposure time on the driver set's clock
  uint64_t sequence = 0;                        // increases by one per frame the driver produced
  std::optional<PanTiltPose> ptu_at_exposure;   // when the camera sits on a known pan-tilt unit
  // Stamped by the daemon's camera feed from the base and heading drivers when the frame arrives.
  std::optional<Pose2D> odometry_at_exposure;
  std::optional<double> heading_at_exposure_rad;  // drivers::Heading::YawRad()
};

}  // namespace robotd::drivers
