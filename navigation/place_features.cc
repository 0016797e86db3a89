#include "navigation/place_features.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "perception/features/detect_features.h"

namespace robotd::navigation {

perception::FeatureSet DetectShotFeatures(const ProjectedShot& shot,
                                          const std::vector<perception::DetectorKind>& detectors,
                                          const perception::FeatureOptions& options, double border_scales) {
  perception::FeatureSet all = perception::DetectFeatures(shot.image, detectors, options);
  cv::Mat distance;
  cv::distanceTransform(shot.mask, distance, cv::DIST_L2, 3);
  perception::FeatureSet kept;
  std::vector<int> rows;
  for (size_t i = 0; i < all.features.size(); ++i) {
    const perception::Feature& feature = all.features[i];
    const int x = std::clamp(static_cast<int>(std::lround(feature.position.x)), 0, distance.cols - 1);
    const int y = std::clamp(static_cast<int>(std::lround(feature.position.y)), 0, distance.rows - 1);
    const float room = distance.at<float>(y, x);
    if (room >= 3 && room >= border_scales * feature.scale) rows.push_back(static_cast<int>(i));
  }
  kept.descriptors = cv::Mat(static_cast<int>(rows.size()), perception::kSiftDimensions, CV_32F);
  for (size_t k = 0; k < rows.size(); ++k) {
    kept.features.push_back(all.features[rows[k]]);
    all.descriptors.row(rows[k]).copyTo(kept.descriptors.row(static_cast<int>(k)));
  }
  return kept;
}

PlaceSignature BuildPlaceSignature(const std::vector<ProjectedShot>& shots,
                                   const std::vector<perception::FeatureSet>& features,
                                   const std::vector<ShotPlacement>& placements, const std::string& detectors,
                                   double covered_from_rad, double covered_to_rad,
                                   PlaceSignatureStats* stats) {
  if (shots.size() != features.size() || shots.size() != placements.size()) {
    throw std::invalid_argument("BuildPlaceSignature: shots, features and placements differ in number");
  }
  PlaceSignature signature;
  signature.detectors = detectors;
  signature.covered_from_rad = covered_from_rad;
  signature.covered_to_rad = covered_to_rad;
  if (!shots.empty()) signature.focal_length_px = shots.front().focal_length_px;
  PlaceSignatureStats counts;
  std::vector<int> source_shot, source_row;
  for (size_t i = 0; i < shots.size(); ++i) {
    const ProjectedShot& shot = shots[i];
    counts.features_detected += static_cast<int>(features[i].size());
    for (size_t k = 0; k < features[i].features.size(); ++k) {
      const perception::Feature& feature = features[i].features[k];
      const double bearing = WrapAngle(placements[i].bearing_rad + shot.AngleOfColumn(feature.position.x));
      // Kept by the shot whose centre is nearest (each overlap is split at its middle).
      size_t owner = i;
      double nearest = std::abs(WrapAngle(bearing - placements[i].bearing_rad));
      for (size_t j = 0; j < shots.size(); ++j) {
        const double distance = std::abs(WrapAngle(bearing - placements[j].bearing_rad));
        if (distance < nearest - 1e-12) nearest = distance, owner = j;
      }
      if (owner != i) {
        ++counts.duplicates_dropped;
        continue;
      }
      PlaceFeature place;
      place.bearing_rad = bearing;
      place.elevation_rad = shot.ElevationOfRow(feature.position.y + placements[i].offset_y_px);
      place.scale_px = feature.scale;
      place.detector = feature.detector;
      signature.features.push_back(place);
      source_shot.push_back(static_cast<int>(i));
      source_row.push_back(static_cast<int>(k));
    }
  }
  signature.descriptors =
      cv::Mat(static_cast<int>(signature.features.size()), perception::kSiftDimensions, CV_32F);
  for (size_t n = 0; n < source_shot.size(); ++n) {
    features[source_shot[n]]
        .descriptors.row(source_row[n])
        .copyTo(signature.descriptors.row(static_cast<int>(n)));
  }
  if (stats != nullptr) *stats = counts;
  return signature;
}

}  // namespace robotd::navigation
