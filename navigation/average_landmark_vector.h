#pragma once
// The Average Landmark Vector (Lambrinos et al 2000; thesis ch. 4.1): the mean of the unit vectors
// pointing, in the floor plane, at the features of a panorama. No depth and no matching: only the
// bearings count. Two panoramas aligned to a common direction give the home vector
// ALV(current) - ALV(home) (eq. 4.3), which points from the current place towards home when the
// landmarks are all at about the same distance (the equal-distance assumption of ch. 4.3.1).
#include <opencv2/core.hpp>
#include <string>
#include <string_view>

#include "navigation/place_signature.h"

namespace robotd::navigation {

// Which part of the panorama's features enters the ALV (ch. 4.3.2: lower / upper half;
// ch. 4.3.3: a band of elevations around the horizon for Vardy's panoramas).
enum class ElevationFilter {
  kFull,           // every feature ("not filtered" in Table 4.4)
  kLowerHalf,      // elevation below the horizon: the closer objects, a room looks more square
  kUpperHalf,      // elevation above the horizon
  kAroundHorizon,  // |elevation| <= AlvOptions::band_half_width_rad
};

std::string_view ElevationFilterName(ElevationFilter filter);  // "full", "lower", "upper", "band"
// Inverse of ElevationFilterName; throws std::invalid_argument naming the unknown value.
ElevationFilter ParseElevationFilter(std::string_view name);

struct AlvOptions {
  ElevationFilter filter = ElevationFilter::kFull;  // Table 4.4: "not filtered" is the thesis' baseline
  // Half width of the band around the horizon, radians (kAroundHorizon only); thesis ch. 4.3.3:
  // 20 degrees above and below the horizon was best on Vardy's panoramas.
  double band_half_width_rad = 20.0 * M_PI / 180.0;
  // Fewer features than this after the filter make the ALV meaningless (a "lost view", ch. 4.3.1
  // limit 2: the projection of the world should not be empty); 1 = only an empty view is lost.
  int min_features = 1;
  // 0: every feature is one landmark (eq. 4.1 as in the thesis). > 0: the circle is cut into
  // sectors of this width and every sector holding at least one feature counts once, at its
  // centre bearing, so a richly textured poster weighs as much as a plain door edge
  // (a 1D occupancy profile, like the edge profiles of Moller et al 2001, ch. 4.2). Radians.
  double bearing_bin_rad = 0;

  void Check() const;
};

// An ALV in the frame of the panorama it was computed from (x forward = bearing 0, y left =
// bearing +90 degrees), with the number of features averaged.
struct AverageLandmarkVector {
  cv::Vec2d vector{0, 0};  // length <= 1 (a mean of unit vectors)
  int feature_count = 0;   // features that passed the filter

  bool valid(const AlvOptions& options) const { return feature_count >= options.min_features; }
};

// True when the feature enters the ALV under the options' elevation filter.
bool PassesElevationFilter(const PlaceFeature& feature, const AlvOptions& options);

// eq. 4.1 with unit vectors: (1/n) sum (cos bearing_i, sin bearing_i) over the filtered features,
// in the signature's own (robot) frame. Zero vector and feature_count 0 when nothing passes.
AverageLandmarkVector ComputeAlv(const PlaceSignature& signature, const AlvOptions& options);

// The vector rotated by `yaw_rad` counter-clockwise: expresses an ALV taken in a robot frame in a
// frame that is rotated by -yaw_rad from it (alignment; the ALV is linear in the unit vectors, so
// rotating the average equals averaging the rotated bearings).
cv::Vec2d Rotated(const cv::Vec2d& vector, double yaw_rad);

// How two panoramas were brought to one direction (thesis ch. 4.1: an external compass reference
// is a prerequisite of the ALV).
enum class AlignmentSource {
  kHeading,        // both panoramas' robot headings from the Heading source (compass / odometry)
  kVisualCompass,  // the current panorama's yaw relative to the home panorama, from localization
};
std::string_view AlignmentSourceName(AlignmentSource source);  // "heading", "visual_compass"

// What is stored with a map node to home to it: the ALV of its panorama in the panorama's own
// frame, and the robot's heading when the panorama was taken (for heading alignment).
struct HomeAlv {
  AverageLandmarkVector alv;
  double heading_rad = 0;  // Heading source's yaw at capture; unused with the visual compass
  AlvOptions options;      // the filter it was computed with (a home vector needs the same on both ends)

  // Versioned little-endian encoding for the map's per-node extension data; Decode throws
  // FileError (core/binary_format.h) naming `source` for a truncated or foreign blob.
  std::string Encode() const;
  static HomeAlv Decode(std::string_view bytes, const std::string& source);
};

HomeAlv MakeHomeAlv(const PlaceSignature& home, double heading_rad, const AlvOptions& options);

// The alignment of the current panorama to the home one.
struct Alignment {
  AlignmentSource source = AlignmentSource::kHeading;
  // kHeading: the current robot heading (same source and frame as HomeAlv::heading_rad).
  // kVisualCompass: yaw of the current robot frame relative to the home panorama's frame
  // (counter-clockwise; a bearing b in the current panorama is b + yaw_rad in the home one).
  double yaw_rad = 0;
};

// A home vector expressed in the current robot frame, ready to drive along.
struct HomeVector {
  cv::Vec2d robot_frame{0, 0};  // x forward, y left
  double direction_rad() const { return std::atan2(robot_frame[1], robot_frame[0]); }
  double magnitude() const { return cv::norm(robot_frame); }
};

// eq. 4.3: ALV(current) - ALV(home) after alignment, returned in the current robot frame.
// Both ALVs must come from the same AlvOptions (the caller's responsibility; the homing
// controller guarantees it).
HomeVector ComputeHomeVector(const AverageLandmarkVector& current, const HomeAlv& home,
                             const Alignment& alignment);

}  // namespace robotd::navigation
