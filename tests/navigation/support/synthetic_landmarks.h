#pragma once
// Point landmarks in the floor plan and the PlaceSignature a robot would see of them: bearings
// and elevations only, as a heading-aligned panorama gives them (tests of ALV homing, ch. 4).
#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

#include "drivers/base.h"
#include "navigation/place_signature.h"

namespace robotd::test_support {

struct Landmark {
  cv::Point2d position_m;
  double height_m = 1.1;  // above the floor; the camera is at kCameraHeightM
};
inline constexpr double kCameraHeightM = 1.1;

// `count` landmarks spread uniformly (seeded) over the walls of the rectangle [0, width] x [0, depth],
// at heights uniform in [0, 2.5] m.
std::vector<Landmark> LandmarksOnWalls(double width_m, double depth_m, int count, uint64_t seed);

// What a robot at `pose` sees: each landmark's bearing relative to pose.theta_rad and its elevation.
navigation::PlaceSignature SignatureSeenFrom(const std::vector<Landmark>& landmarks,
                                             const drivers::Pose2D& pose);

}  // namespace robotd::test_support
