#pragma once
// Where the camera sits on the robot: base pose + pan-tilt angles + the mounting offsets give the
// camera's optical centre and viewing direction (what the renderer needs).
#include "drivers/base.h"
#include "drivers/frame.h"
#include "drivers/sim/renderer.h"

namespace robotd::drivers::sim {

struct CameraMount {
  // Where the PTU's pan and tilt axes cross, in the base frame (x forward, y left, z up from the
  // floor). The thesis raised the camera platform for a human-like view of tables (ch. 1).
  cv::Point3d axes_m{0.10, 0.0, 1.05};
  double optical_forward_m = 0.04;  // optical centre in front of the tilt axis (along the optical axis)
  double optical_up_m = 0.05;       // optical centre above the tilt axis (perpendicular to it)
};

CameraPose CameraPoseFor(const Pose2D& base, const PanTiltPose& ptu, const CameraMount& mount);

}  // namespace robotd::drivers::sim
