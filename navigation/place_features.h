#pragma once
// The place features of a panorama (thesis ch. 3.1, last paragraph): detected in each projected
// shot, not in the blended panorama (blending seams would add false regions), and placed on the
// panorama's cylinder by their bearing and elevation. A region that two neighbouring shots both
// see is kept once: from the shot whose centre is nearer to it.
#include <vector>

#include "navigation/cylindrical_projection.h"
#include "navigation/place_signature.h"
#include "perception/features/feature.h"
#include "perception/features/feature_options.h"

namespace robotd::navigation {

// Where a projected shot lies on the panorama cylinder.
struct ShotPlacement {
  double bearing_rad = 0;  // of the shot's optical axis (its column center_x_px), from pan 0
  double offset_y_px = 0;  // row y of this shot is row y + offset_y_px of the first shot
};

// Features of one projected shot. Regions closer to the edge of the projected area (the black
// surround of the cylinder image) than `border_scales` times their scale, or than 3 pixels, are
// dropped: the artificial border makes corners and blobs of its own.
perception::FeatureSet DetectShotFeatures(const ProjectedShot& shot,
                                          const std::vector<perception::DetectorKind>& detectors,
                                          const perception::FeatureOptions& options,
                                          double border_scales = 1.5);

struct PlaceSignatureStats {
  int features_detected = 0;   // over all shots
  int duplicates_dropped = 0;  // seen by a neighbour whose centre is nearer
};

// Builds the signature from every shot's features and placement. `detectors` is the label
// written into the signature ("M+HA+HE"); `covered_from_rad`/`covered_to_rad` the sweep's sector.
PlaceSignature BuildPlaceSignature(const std::vector<ProjectedShot>& shots,
                                   const std::vector<perception::FeatureSet>& features,
                                   const std::vector<ShotPlacement>& placements, const std::string& detectors,
                                   double covered_from_rad, double covered_to_rad,
                                   PlaceSignatureStats* stats = nullptr);

}  // namespace robotd::navigation
