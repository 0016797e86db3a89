#pragma once
// Registration of two neighbouring cylinder shots (thesis ch. 3.1, step 2): the displacement
// dt = (tx, ty) with point_in_b = point_in_a + dt, found by the first of three methods that works:
//   (i)   feature matches and RANSAC on the translation;
//   (ii)  the peak of the normalized correlation of the two shots' Canny edge maps;
//   (iii) the pan the unit reports, tx = f phi, ty = 0.
// Shot b is the one taken after a, at pan phi further to the left: the scene moves right in b,
// so tx = f phi > 0.
#include <cstdint>
#include <opencv2/core.hpp>
#include <string_view>

#include "navigation/cylindrical_projection.h"
#include "perception/features/feature.h"

namespace robotd::navigation {

enum class RegistrationMethod : uint8_t { kFeatures = 0, kEdges = 1, kPanTilt = 2 };
std::string_view RegistrationMethodName(RegistrationMethod method);  // "features", "edges", "ptu"

struct ShotRegistrationOptions {
  // Nearest/second-nearest descriptor distance ratio for registration matches. 0.8: Lowe 2004
  // (neighbouring shots of one sweep look alike, a loose test keeps more true matches).
  float max_distance_ratio = 0.8f;
  // A match agrees with a translation when its displacement is this close, pixels. 2: about the
  // localization accuracy of affine regions on 640x480 images (chosen).
  double inlier_tolerance_px = 2;
  // Method (i) needs this many agreeing matches ("sufficient feature points", ch. 3.1; chosen).
  int min_feature_inliers = 8;
  // RANSAC hypotheses (one match each); with fewer matches every match is tried. Seeded.
  int ransac_iterations = 200;
  uint64_t seed = 1;
  // A registration further than this from the reported pan is taken for a false one (the unit is
  // accurate to a motor step, 0.05 deg), radians. 3 deg (chosen); also the edge search range.
  double max_pan_disagreement_rad = 3 * M_PI / 180;
  // Largest vertical displacement searched and accepted, pixels ("small vertical translations",
  // ch. 3.1). 12 (chosen, about 1 deg at f = 772 px).
  int max_vertical_px = 12;
  // Canny hysteresis thresholds on 8-bit grey (chosen, the common 1:2 ratio).
  double canny_low = 40, canny_high = 80;
  // Edge maps are smoothed by a Gaussian of this sigma before correlating, pixels (a peak that
  // tolerates one-pixel edge jitter; chosen).
  double edge_blur_sigma_px = 1.5;
  // Method (ii) needs this share of edge pixels in the overlap ("small amounts of texture")...
  double min_edge_fraction = 0.005;
  // ...and a normalized correlation peak at least this high (chosen: unrelated edge maps stay
  // below 0.25 on the simulated worlds).
  double min_edge_correlation = 0.35;
  // The correlation peak must exceed the correlation at the ends of the search range by this
  // much in a direction for that direction to count as measured (chosen: 0.05).
  double min_peak_contrast = 0.05;
  // Method (ii) needs an overlap at least this wide after the search margins, pixels.
  int min_overlap_px = 16;
  void Check() const;
};

struct ShotRegistration {
  RegistrationMethod method = RegistrationMethod::kPanTilt;
  double tx_px = 0, ty_px = 0;
  double reported_pan_rad = 0;  // phi the unit reported between the shots
  int feature_matches = 0;      // (i): matches tried
  int feature_inliers = 0;      // (i): matches that agree with (tx, ty)
  double edge_correlation = 0;  // (ii): peak value when tried
  // Pan between the shots that the registration implies, tx / f.
  double pan_rad(double focal_length_px) const { return tx_px / focal_length_px; }
};

// Registers b against a. `features_a`/`features_b` are the shots' features in cylinder pixels
// (may be empty: method (i) is skipped). `reported_pan_rad` is pan(b) - pan(a) as the unit
// reported it.
ShotRegistration RegisterShots(const ProjectedShot& a, const perception::FeatureSet& features_a,
                               const ProjectedShot& b, const perception::FeatureSet& features_b,
                               double reported_pan_rad, const ShotRegistrationOptions& options = {});

// The methods on their own: false when the method does not apply (`out` then keeps what was
// measured on the way: matches, inliers, correlation).
bool RegisterByFeatures(const ProjectedShot& a, const perception::FeatureSet& features_a,
                        const ProjectedShot& b, const perception::FeatureSet& features_b,
                        double expected_tx_px, const ShotRegistrationOptions& options, ShotRegistration* out);
bool RegisterByEdges(const ProjectedShot& a, const ProjectedShot& b, double expected_tx_px,
                     const ShotRegistrationOptions& options, ShotRegistration* out);

}  // namespace robotd::navigation
