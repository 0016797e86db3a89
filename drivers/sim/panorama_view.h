#pragma once
// A full 360-degree cylindrical panorama of the simulated world from one point, for grids of
// panoramas with known positions (thesis ch. 4.3.2: panoramas on a grid, constant orientation).
// An ideal panoramic camera: N pinhole views rendered by RenderView at known yaws around one
// optical centre, resampled onto the cylinder, so no registration error enters (the robot's own
// sweep-and-stitch panoramas are the panorama acquisition's job).
//
// Image conventions (those of navigation/unwrapped_panorama.h, kCylindrical, default geometry):
// column u looks at bearing (width/2 - u) * 2 pi / width counter-clockwise from `heading_rad`;
// row v at elevation atan((height/2 - v) / f) with f = width / (2 pi) (square pixels).
#include <opencv2/core.hpp>

#include "drivers/sim/renderer.h"
#include "drivers/sim/world.h"

namespace robotd::drivers::sim {

struct PanoramaViewOptions {
  int width_px = 1440;            // 4 px per degree; the thesis' stitched panoramas were ~3x finer
  double half_height_rad = 0.70;  // +-40 degrees of elevation, a little more than one 640x480 shot's 35
  int shots = 8;                  // pinhole views around the circle (45 degrees each, as the thesis' camera)
  double supersampling = 1.5;     // shots rendered at this multiple of the cylinder's resolution
  RenderOptions render;  // brightness, filtering and lighting of the shots (size and focal are set here)

  void Check() const;
};

// The panorama seen from `optical_centre_m` with bearing 0 towards `heading_rad` (counter-clockwise
// from +x); BGR, width_px x (2 f tan(half_height_rad)) pixels.
cv::Mat RenderPanorama(const World& world, cv::Point3d optical_centre_m, double heading_rad,
                       const PanoramaViewOptions& options);

}  // namespace robotd::drivers::sim
