#include "navigation/unwrapped_panorama.h"

#include <fmt/format.h>

#include <cmath>
#include <opencv2/core.hpp>
#include <stdexcept>

#include "perception/features/detect_features.h"

namespace robotd::navigation {

double UnwrappedPanoramaGeometry::BearingRad(double column_px, int width_px) const {
  const double forward = forward_column_px < 0 ? width_px / 2.0 : forward_column_px;
  return WrapAngle((forward - column_px) * 2 * M_PI / width_px);
}

double UnwrappedPanoramaGeometry::ElevationRad(double row_px, int width_px, int height_px) const {
  const double horizon = horizon_row_px < 0 ? height_px / 2.0 : horizon_row_px;
  const double scale = vertical_scale_px > 0 ? vertical_scale_px : width_px / (2 * M_PI);
  const double offset = (horizon - row_px) / scale;
  return vertical == Vertical::kCylindrical ? std::atan(offset) : offset;
}

void UnwrappedFeatureOptions::Check() const {
  perception::ParseDetectorCombination(detectors);  // throws naming the bad label
  features.Check();
  if (wrap_margin_px < 0) {
    throw std::invalid_argument(
        fmt::format("UnwrappedFeatureOptions.wrap_margin_px: must be >= 0, got {}", wrap_margin_px));
  }
}

PlaceSignature SignatureFromUnwrappedPanorama(const cv::Mat& image, const UnwrappedPanoramaGeometry& geometry,
                                              const UnwrappedFeatureOptions& options) {
  options.Check();
  if (image.empty()) throw std::invalid_argument("SignatureFromUnwrappedPanorama: empty image");
  const int width = image.cols;
  const int margin = std::min(options.wrap_margin_px, width / 2);
  cv::Mat padded;
  cv::copyMakeBorder(image, padded, 0, 0, margin, margin, cv::BORDER_WRAP);
  const perception::FeatureSet found =
      perception::DetectFeatures(padded, options.detectors, options.features);

  PlaceSignature signature;
  signature.detectors = options.detectors;
  signature.focal_length_px = width / (2 * M_PI);
  std::vector<int> kept;
  for (size_t i = 0; i < found.features.size(); ++i) {
    const perception::Feature& feature = found.features[i];
    const double column = feature.position.x - margin;
    if (column < 0 || column >= width) continue;  // the copy of a region found in the image itself
    PlaceFeature place;
    place.bearing_rad = geometry.BearingRad(column, width);
    place.elevation_rad = geometry.ElevationRad(feature.position.y, width, image.rows);
    place.scale_px = feature.scale;
    place.detector = feature.detector;
    signature.features.push_back(place);
    kept.push_back(static_cast<int>(i));
  }
  signature.descriptors = cv::Mat(static_cast<int>(kept.size()), perception::kSiftDimensions, CV_32F);
  for (size_t row = 0; row < kept.size(); ++row)
    found.descriptors.row(kept[row]).copyTo(signature.descriptors.row(static_cast<int>(row)));
  return signature;
}

}  // namespace robotd::navigation
