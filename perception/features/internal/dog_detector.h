#pragma once
// DoG detection with OpenCV's SIFT and its own descriptor (the thesis used Lowe's DoG + SIFT).
#include <opencv2/core.hpp>

#include "perception/features/feature.h"
#include "perception/features/feature_options.h"

namespace robotd::perception::internal {

// `gray8` is CV_8UC1. `max_features` 0 keeps all, else the strongest |response| ones.
FeatureSet DetectDog(const cv::Mat& gray8, const DogOptions& options, int max_features, float clip_threshold);

// Number of DoG keypoints only (no descriptors), for the image attributes.
int CountDog(const cv::Mat& gray8, const DogOptions& options);

}  // namespace robotd::perception::internal
