#pragma once
// The place signature of one camera view instead of a panorama: the single-image mode of global
// localization (thesis ch. 3.4.2, for a robot that cannot sweep). Each feature is placed on the
// cylinder by the ray through its pixel (pinhole camera, principal point at the image centre), so
// the result matches panoramas and other views with the same planar essential matrix.
#include <opencv2/core.hpp>
#include <string>

#include "navigation/place_signature.h"
#include "perception/features/feature.h"
#include "perception/features/feature_options.h"

namespace robotd::navigation {

// Bearing (to the left) and elevation (up) of pixel (u, v) of a view whose optical axis points at
// bearing `pan_rad`, elevation 0.
void ViewPixelToCylinder(double u, double v, const cv::Size& image_size, double focal_length_px, double pan_rad,
                         double* bearing_rad, double* elevation_rad);

// Detects `detectors` (e.g. "M+HA+HE") in the image and builds the signature of the view, which
// covers the sector of its horizontal field of view around `pan_rad`. Throws std::invalid_argument
// for a focal length <= 0, and what DetectFeatures throws for an unusable image.
PlaceSignature SignatureOfView(const cv::Mat& image, double focal_length_px, const std::string& detectors,
                               double pan_rad = 0, const perception::FeatureOptions& features = {});

}  // namespace robotd::navigation
