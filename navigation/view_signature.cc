#include "navigation/view_signature.h"

#include <cmath>
#include <stdexcept>

#include "perception/features/detect_features.h"

namespace robotd::navigation {

void ViewPixelToCylinder(double u, double v, const cv::Size& image_size, double focal_length_px, double pan_rad,
                         double* bearing_rad, double* elevation_rad) {
  const double cx = (image_size.width - 1) / 2.0, cy = (image_size.height - 1) / 2.0;
  // The ray (u - cx, v - cy, f) in camera coordinates (x right, y down); bearings grow to the left.
  *bearing_rad = WrapAngle(pan_rad - std::atan2(u - cx, focal_length_px));
  *elevation_rad = std::atan2(cy - v, std::hypot(u - cx, focal_length_px));
}

PlaceSignature SignatureOfView(const cv::Mat& image, double focal_length_px, const std::string& detectors,
                               double pan_rad, const perception::FeatureOptions& features) {
  if (!(focal_length_px > 0)) throw std::invalid_argument("SignatureOfView: the focal length must be > 0");
  const perception::FeatureSet set = perception::DetectFeatures(image, detectors, features);
  PlaceSignature signature;
  signature.detectors = detectors;
  signature.focal_length_px = focal_length_px;
  signature.features.reserve(set.features.size());
  signature.descriptors = cv::Mat(0, perception::kSiftDimensions, CV_32F);
  for (size_t i = 0; i < set.features.size(); ++i) {
    const auto& feature = set.features[i];
    PlaceFeature place;
    ViewPixelToCylinder(feature.position.x, feature.position.y, image.size(), focal_length_px, pan_rad,
                        &place.bearing_rad, &place.elevation_rad);
    place.scale_px = feature.scale;
    place.detector = feature.detector;
    signature.features.push_back(place);
    signature.descriptors.push_back(set.descriptors.row(static_cast<int>(i)));
  }
  const double half_fov = std::atan2(image.cols / 2.0, focal_length_px);
  signature.covered_from_rad = WrapAngle(pan_rad - half_fov);
  signature.covered_to_rad = WrapAngle(pan_rad + half_fov);
  return signature;
}

}  // namespace robotd::navigation
