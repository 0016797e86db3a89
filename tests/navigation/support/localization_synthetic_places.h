#pragma once
// Synthetic places for the localization tests: rooms of 3D landmarks, each with its own random
// SIFT-like descriptor and detector, seen from poses on a flat floor. Exact geometry, so yaw and
// translation direction have a known truth; descriptor noise, dropped landmarks and clutter
// features make the matching realistic.
#include <cstdint>
#include <vector>

#include "navigation/place_signature.h"

namespace robotd::navigation::synthetic_places {

// Floor frame: x and z horizontal, y up; a heading h turns the robot's z axis (bearing 0) by h
// counter-clockwise, so a landmark at world azimuth a = atan2(x, z) has bearing a - h.
struct FloorPose {
  double x_m = 0, z_m = 0;
  double heading_rad = 0;
};

struct SyntheticRoom {
  std::vector<cv::Vec3d> landmarks;  // y relative to the camera height
  cv::Mat descriptors;               // one CV_32F row per landmark, unit L2
  std::vector<perception::DetectorKind> detectors;
  uint64_t seed = 0;  // mixed into every view's seed, so two rooms never share clutter
};

// `count` landmarks on the walls of a square room of half-size `half_size_m` around the origin.
SyntheticRoom MakeRoom(int count, double half_size_m, uint64_t seed);

struct ViewOptions {
  double descriptor_noise = 0.02;  // per-dimension Gaussian sigma before renormalization
  double bearing_noise_rad = 0.001;
  double drop_fraction = 0.2;  // landmarks not detected in this view
  int clutter = 50;            // features with random descriptors at random bearings
  uint64_t seed = 1;
};

// The signature of `room` seen from `pose`.
PlaceSignature ViewRoom(const SyntheticRoom& room, const FloorPose& pose, const ViewOptions& options);

// Truth for a query at `query` against a reference at `reference`.
double TrueYaw(const FloorPose& query, const FloorPose& reference);
double TrueTranslationDirection(const FloorPose& query, const FloorPose& reference);

}  // namespace robotd::navigation::synthetic_places
