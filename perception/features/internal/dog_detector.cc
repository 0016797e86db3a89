#include "perception/features/internal/dog_detector.h"

#include <cmath>
#include <opencv2/features2d.hpp>
#include <vector>

#include "perception/features/sift_normalization.h"

namespace robotd::perception::internal {

namespace {

cv::Ptr<cv::SIFT> MakeSift(const DogOptions& options, int max_features) {
  return cv::SIFT::create(max_features, options.octave_layers, options.contrast_threshold,
                          options.edge_threshold, options.sigma, CV_32F);
}

}  // namespace

FeatureSet DetectDog(const cv::Mat& gray8, const DogOptions& options, int max_features,
                     float clip_threshold) {
  std::vector<cv::KeyPoint> keypoints;
  cv::Mat descriptors;
  MakeSift(options, max_features)->detectAndCompute(gray8, cv::noArray(), keypoints, descriptors);
  FeatureSet set;
  if (keypoints.empty()) return set;
  set.features.reserve(keypoints.size());
  for (const cv::KeyPoint& keypoint : keypoints) {
    Feature feature;
    feature.position = keypoint.pt;
    feature.scale = keypoint.size / 2;  // OpenCV's size is twice the detection sigma
    // OpenCV reports degrees counter-clockwise in a y-up frame turned into 360 - angle, which is
    // the same direction measured in our y-down image coordinates.
    feature.orientation_rad = static_cast<float>(keypoint.angle * CV_PI / 180.0);
    feature.detector = DetectorKind::kDoG;
    feature.response = keypoint.response;
    set.features.push_back(feature);
  }
  // OpenCV scales the unit vector by 512 and saturates to 0..255 after clipping at 0.2;
  // renormalizing gives our unit-length convention.
  descriptors.convertTo(set.descriptors, CV_32F);
  NormalizeSiftDescriptors(set.descriptors, clip_threshold);
  return set;
}

int CountDog(const cv::Mat& gray8, const DogOptions& options) {
  std::vector<cv::KeyPoint> keypoints;
  MakeSift(options, 0)->detect(gray8, keypoints);
  return static_cast<int>(keypoints.size());
}

}  // namespace robotd::perception::internal
