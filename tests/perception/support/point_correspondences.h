#pragma once
// Model -> frame correspondences under a known mapping, for the pose estimation tests (affine,
// thesis ch. 5; homography, issue 18).
#include <cstdint>
#include <functional>
#include <opencv2/core.hpp>
#include <vector>

#include "perception/sift_recognition/affine_estimation.h"

namespace robotd::test_support {

// `inliers` model points drawn uniformly in `model_area`, each paired with map(point) plus
// Gaussian noise of `noise_px` per axis; then `outliers` pairs of a model point in `model_area`
// and a frame point drawn uniformly in `outlier_frame_area`. The same seed gives the same points.
std::vector<perception::PointCorrespondence> NoisyCorrespondences(
    const std::function<cv::Point2d(cv::Point2d)>& map, int inliers, int outliers, double noise_px,
    uint64_t seed, const cv::Rect2d& model_area, const cv::Rect2d& outlier_frame_area);

}  // namespace robotd::test_support
