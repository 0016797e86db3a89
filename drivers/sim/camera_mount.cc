#include "drivers/sim/camera_mount.h"

#include <cmath>

namespace robotd::drivers::sim {

CameraPose CameraPoseFor(const Pose2D& base, const PanTiltPose& ptu, const CameraMount& mount) {
  const double cb = std::cos(base.theta_rad), sb = std::sin(base.theta_rad);
  const cv::Point3d axes(base.x_m + cb * mount.axes_m.x - sb * mount.axes_m.y,
                         base.y_m + sb * mount.axes_m.x + cb * mount.axes_m.y, mount.axes_m.z);
  CameraPose pose;
  pose.yaw_rad = base.theta_rad + ptu.pan_rad;
  pose.tilt_rad = ptu.tilt_rad;
  const double cy = std::cos(pose.yaw_rad), sy = std::sin(pose.yaw_rad);
  const double ct = std::cos(pose.tilt_rad), st = std::sin(pose.tilt_rad);
  // Forward along the optical axis, up along the camera's own up direction (both tilt with it).
  const cv::Point3d forward(ct * cy, ct * sy, st), up(-st * cy, -st * sy, ct);
  pose.position_m = axes + forward * mount.optical_forward_m + up * mount.optical_up_m;
  return pose;
}

}  // namespace robotd::drivers::sim
