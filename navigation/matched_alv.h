#pragma once
// The Average Landmark Vector over matched landmarks: eq. 4.3 taken only over the features that
// the current and the home panorama have in common (descriptor matches), an extension of the
// thesis' ALV (ch. 4), which averages every feature of each panorama. Still bearings only, no
// depth, one equal-distance assumption; what changes is that a feature seen from one place only
// (occluded, out of the band, not detected) no longer moves the average. Why it matters in rooms
// with a few richly textured posters: with the thesis' ALV, the features a poster gains or loses
// between two places swamp the small bearing changes the home vector is made of
// (docs/homing.md).
//
// For a landmark at distance D seen in direction u, a displacement d of the robot changes u by
// about -(I - u u^T) d / D. Averaged over the matched landmarks with equal D:
//   mean(u_current - u_home) ~ -M d / D,  M = mean(I - u u^T),
// so the home direction -d is that of M^-1 mean(u_current - u_home). The thesis' ALV is the same
// vector without M^-1, which is right when the landmarks surround the robot evenly (M = I / 2);
// `correct_anisotropy` applies M^-1 (regularized), for landmarks that cluster in a few directions.
#include <opencv2/core.hpp>

#include "navigation/average_landmark_vector.h"
#include "navigation/place_matching.h"

namespace robotd::navigation {

// The defaults are the setting chosen on the square room and the apartment (docs/homing.md,
// "ALV over matched landmarks"): the band of 20 degrees around the horizon (floor and ceiling
// tiles repeat, and their wrong matches swamp the average), the consensus filter, 5 matches.
struct MatchedAlvOptions {
  MatchedAlvOptions() { alv.filter = ElevationFilter::kAroundHorizon; }
  AlvOptions alv;  // the elevation filter (both ends of a match must pass it); bins are not used
  PlaceMatchOptions match;  // ratio test, reciprocal, per detector (the localization's matcher)
  // Fewer matches than this left after the bearing check and the consensus filter: no home
  // vector (valid false), a "lost view" (ch. 4.3.1).
  int min_matches = 5;
  // Matches whose aligned bearings differ by more than this are dropped as wrong (a displacement
  // of a few metres turns few landmarks by more; radians, pi = keep all).
  double max_bearing_change_rad = M_PI / 2;
  // Drop the matches that disagree with the direction most matches allow. Whatever the
  // distances, a landmark seen in direction u_home from home and u_current from here puts home in
  // the cone of u_current and -u_home (home - here = r_c u_current - r_h u_home, r > 0): each
  // match allows an arc of directions, and a wrong match's arc usually misses the direction where
  // the most arcs overlap. Arcs are widened by `consensus_tolerance_rad` on each side (bearing
  // noise). Only the filter uses the cones; the home vector is still the average.
  bool consensus_filter = true;
  double consensus_tolerance_rad = 1.0 * M_PI / 180;
  bool correct_anisotropy = true;
  // Added to M's diagonal before inverting, relative to its trace (keeps M^-1 bounded when every
  // landmark lies in one direction); > 0.
  double regularization = 0.05;

  void Check() const;  // throws std::invalid_argument naming the field
};

struct MatchedHomeVector {
  HomeVector vector;  // in the current robot frame, like ComputeHomeVector
  int matches = 0;    // descriptor matches that passed the filter and the bearing check
  int consensus = 0;  // of those, the ones the consensus filter kept (= matches without it)
  bool valid = false;
};

// Home vector from `current` towards `home`. `current_to_home_yaw_rad` rotates a bearing of the
// current panorama into the home panorama's frame (b_home = b_current + yaw): with the Heading
// source, current heading - home heading; with the visual compass, the relative yaw of
// localization (Alignment::yaw_rad).
MatchedHomeVector ComputeMatchedHomeVector(const IndexedPlace& current, const IndexedPlace& home,
                                           double current_to_home_yaw_rad, const MatchedAlvOptions& options);

}  // namespace robotd::navigation
