#pragma once
// Small scenes for the SIFT recognition tests: opencv-doc photos as models, pasted by known affine
// transforms into a cluttered background photo.
#include <opencv2/core.hpp>
#include <string>

namespace robotd::test_support {

// An opencv-doc photo (ROBOTD_OPENCV_DATA_DIR), BGR, resized so its longer side is `longer_side`.
// Empty when missing.
cv::Mat ModelPhoto(const std::string& name, int longer_side);

// `background` (any photo) resized and cropped to `size`, dimmed to half contrast so pasted
// objects dominate but the clutter still yields features.
cv::Mat ClutterFrame(const std::string& background, cv::Size size);

// Warps `model` by `affine` (model -> frame) onto `frame`, leaving the rest of `frame` as is.
void PasteAffine(cv::Mat& frame, const cv::Mat& model, const cv::Matx23d& affine);

// Rotation by angle_rad and scale about the origin, then translation.
cv::Matx23d SimilarityPose(double scale, double angle_rad, cv::Point2d translation);

}  // namespace robotd::test_support
