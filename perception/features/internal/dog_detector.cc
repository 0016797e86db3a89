#include "perception/features/internal/dog_detector.h"

#include <algorithm>
#include <cmath>
#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "perception/features/sift_normalization.h"

namespace robotd::perception::internal {

namespace {

// Blur OpenCV's SIFT assumes its input already carries (Lowe 2004 sec. 3.3: 0.5 px camera blur).
constexpr double kAssumedInputBlurPx = 0.5;

cv::Ptr<cv::SIFT> MakeSift(const DogOptions& options, int max_features) {
  return cv::SIFT::create(max_features, options.octave_layers, options.contrast_threshold,
                          options.edge_threshold, options.sigma, CV_32F);
}

// What cv::SIFT is run on: the image itself (first_octave_scale 2: OpenCV doubles it), or a copy
// reduced by first_octave_scale / 2 so that OpenCV's doubled first octave samples the input at
// first_octave_scale. The copy is smoothed first so that it carries the 0.5 px blur OpenCV
// assumes, in its own pixels: sigma_pre^2 = (0.5 / f)^2 - 0.5^2 in input pixels.
struct SiftInput {
  cv::Mat image;
  double factor_x = 1, factor_y = 1;  // reduced / input pixel ratio per axis (exact after rounding)
  bool reduced = false;
};

SiftInput PrepareSiftInput(const cv::Mat& gray8, const DogOptions& options) {
  SiftInput input;
  const double factor = options.first_octave_scale / 2;
  if (factor >= 1) {
    input.image = gray8;
    return input;
  }
  const cv::Size size(std::max(1, static_cast<int>(std::lround(gray8.cols * factor))),
                      std::max(1, static_cast<int>(std::lround(gray8.rows * factor))));
  const double sigma_pre =
      std::sqrt(std::pow(kAssumedInputBlurPx / factor, 2) - kAssumedInputBlurPx * kAssumedInputBlurPx);
  cv::Mat smoothed;
  cv::GaussianBlur(gray8, smoothed, cv::Size(), sigma_pre, sigma_pre, cv::BORDER_REFLECT_101);
  cv::resize(smoothed, input.image, size, 0, 0, cv::INTER_LINEAR);
  input.factor_x = static_cast<double>(size.width) / gray8.cols;
  input.factor_y = static_cast<double>(size.height) / gray8.rows;
  input.reduced = true;
  return input;
}

// OpenCV reports doubled-octave positions as (doubled pixel) / 2, which, with resize's pixel-centre
// convention (doubled x = 2 x + 0.5), is 0.25 px right of and below the true position. The old path
// (first_octave_scale 2) keeps OpenCV's positions unchanged; the reduced path removes that offset
// and then maps pixel centres back: x_in = (x_reduced + 0.5) / f - 0.5.
cv::Point2f ToInputPixels(const cv::Point2f& reported, const SiftInput& input) {
  if (!input.reduced) return reported;
  constexpr double kDoublingOffsetPx = 0.25;
  return {static_cast<float>((reported.x - kDoublingOffsetPx + 0.5) / input.factor_x - 0.5),
          static_cast<float>((reported.y - kDoublingOffsetPx + 0.5) / input.factor_y - 0.5)};
}

}  // namespace

FeatureSet DetectDog(const cv::Mat& gray8, const DogOptions& options, int max_features,
                     float clip_threshold) {
  options.Check();
  const SiftInput input = PrepareSiftInput(gray8, options);
  std::vector<cv::KeyPoint> keypoints;
  cv::Mat descriptors;
  MakeSift(options, max_features)->detectAndCompute(input.image, cv::noArray(), keypoints, descriptors);
  FeatureSet set;
  if (keypoints.empty()) return set;
  set.features.reserve(keypoints.size());
  const double scale_to_input = 2.0 / (input.factor_x + input.factor_y);
  for (const cv::KeyPoint& keypoint : keypoints) {
    Feature feature;
    feature.position = ToInputPixels(keypoint.pt, input);
    // OpenCV's size is twice the detection sigma.
    feature.scale = static_cast<float>(keypoint.size / 2 * scale_to_input);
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
  options.Check();
  std::vector<cv::KeyPoint> keypoints;
  MakeSift(options, 0)->detect(PrepareSiftInput(gray8, options).image, keypoints);
  return static_cast<int>(keypoints.size());
}

}  // namespace robotd::perception::internal
