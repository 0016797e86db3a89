#pragma once
// Renders what a pinhole camera sees in a World. Walls and objects are vertical planes and
// horizontal slabs, so each pixel's ray is intersected exactly with the few surfaces that its
// azimuth can reach (a per-frame table of candidates per azimuth bin); tilt is a real rotation of
// the camera, not a shift. Pure: no state between calls, no threads.
#include <optional>

#include <opencv2/core.hpp>

#include "drivers/sim/world.h"

namespace robotd::drivers::sim {

// Where the optical centre is and where the optical axis points. Image x grows to the right,
// y downwards; the camera has no roll.
struct CameraPose {
  cv::Point3d position_m;  // optical centre, world frame
  double yaw_rad = 0;      // azimuth of the optical axis, counter-clockwise from +x
  double tilt_rad = 0;     // elevation of the optical axis, positive up
};

struct RenderOptions {
  int width_px = 640;              // thesis setup: Sony DFW-VL500 at 640x480 (ch. 1)
  int height_px = 480;
  double focal_length_px = 772.5;  // 45 degrees horizontal field of view at 640 px (thesis ch. 3: 45-degree views)
  double principal_x_px = -1;      // principal point; negative means the image centre ((w-1)/2)
  double principal_y_px = -1;
  double brightness = 1;           // exposure x gain x lighting factor applied to every pixel (1 = reference)
  bool bilinear = true;            // bilinear texture filtering (false: nearest texel, faster, blockier)
  std::optional<Lighting> lighting;  // replaces the world's lighting (a lighting change) when set

  void Check() const;  // throws std::invalid_argument naming the field
};

// Throws std::invalid_argument when the options are out of range or the camera looks so steeply
// up or down that a row of the image has no horizontal direction (beyond about 87 degrees).
cv::Mat RenderView(const World& world, const CameraPose& pose, const RenderOptions& options);

// The pixel where a world point appears (pinhole model, same conventions as RenderView);
// false when the point is behind the camera.
bool ProjectPoint(const CameraPose& pose, const RenderOptions& options, cv::Point3d point, cv::Point2d* pixel);

// Length along `direction` (any non-zero length) from `origin` to the first surface, the floor
// or the ceiling; +inf when the ray leaves everything. Slow (tests every surface): for one-off
// queries such as the depth at the image centre.
double DistanceAlongRay(const World& world, cv::Point3d origin, cv::Vec3d direction);

}  // namespace robotd::drivers::sim
