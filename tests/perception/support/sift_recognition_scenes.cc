#include "perception/support/sift_recognition_scenes.h"

#include <cmath>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace robotd::test_support {

cv::Mat ModelPhoto(const std::string& name, int longer_side) {
  const cv::Mat photo = cv::imread(std::string(ROBOTD_OPENCV_DATA_DIR) + "/" + name, cv::IMREAD_COLOR);
  if (photo.empty()) return photo;
  const double factor = static_cast<double>(longer_side) / std::max(photo.cols, photo.rows);
  cv::Mat resized;
  cv::resize(photo, resized, cv::Size(), factor, factor, cv::INTER_AREA);
  return resized;
}

cv::Mat ClutterFrame(const std::string& background, cv::Size size) {
  const cv::Mat photo = cv::imread(std::string(ROBOTD_OPENCV_DATA_DIR) + "/" + background, cv::IMREAD_COLOR);
  if (photo.empty()) return photo;
  const double factor =
      std::max(static_cast<double>(size.width) / photo.cols, static_cast<double>(size.height) / photo.rows);
  cv::Mat resized;
  cv::resize(photo, resized, cv::Size(), factor, factor, cv::INTER_AREA);
  cv::Mat frame = resized(cv::Rect(0, 0, size.width, size.height)).clone();
  frame.convertTo(frame, -1, 0.5, 64);
  return frame;
}

void PasteAffine(cv::Mat& frame, const cv::Mat& model, const cv::Matx23d& affine) {
  cv::warpAffine(model, frame, cv::Mat(affine), frame.size(), cv::INTER_LINEAR, cv::BORDER_TRANSPARENT);
}

cv::Matx23d SimilarityPose(double scale, double angle_rad, cv::Point2d translation) {
  const double c = scale * std::cos(angle_rad), s = scale * std::sin(angle_rad);
  return cv::Matx23d(c, -s, translation.x, s, c, translation.y);
}

}  // namespace robotd::test_support
