#pragma once
// MSER regions (OpenCV) turned into affine frames from their second moments (thesis 2.4.1) and
// described on the normalized measurement region.
#include <opencv2/core.hpp>
#include <vector>

#include "perception/features/feature.h"
#include "perception/features/feature_options.h"
#include "perception/features/internal/covariant_scale_space.h"

namespace robotd::perception::internal {

// Mean and covariance (pixels^2) of a pixel set; each pixel counts as a unit square, which adds
// 1/12 to the variances so a one-pixel-wide region still has a positive definite covariance.
struct RegionMoments {
  cv::Point2d mean;
  cv::Matx22d covariance;
};
RegionMoments ComputeRegionMoments(const std::vector<cv::Point>& pixels);

// The unoriented frame whose descriptor window (+-6 units, Lowe 2004) covers the moment ellipse
// (semi-axes 2 sqrt(eigenvalues), exact for a filled ellipse) scaled by measurement_region_scale:
// frame = measurement_region_scale / 3 * covariance^(1/2).
cv::Matx22f MserFrame(const RegionMoments& moments, double measurement_region_scale);

// `gray8` is CV_8UC1, `scale_space` holds the same image. Each region gets one feature per
// dominant orientation.
FeatureSet DetectMser(const cv::Mat& gray8, const CovariantScaleSpace& scale_space,
                      const MserOptions& options, const DescriptorOptions& descriptor_options,
                      int max_features);

}  // namespace robotd::perception::internal
