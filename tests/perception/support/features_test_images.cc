#include "perception/support/features_test_images.h"

#include <cmath>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace robotd::test_support {

cv::Mat PhotoCrop(const std::string& name, cv::Size size) {
  const cv::Mat photo = cv::imread(std::string(ROBOTD_OPENCV_DATA_DIR) + "/" + name, cv::IMREAD_GRAYSCALE);
  if (photo.empty() || photo.cols < size.width || photo.rows < size.height) return {};
  const cv::Rect centre((photo.cols - size.width) / 2, (photo.rows - size.height) / 2, size.width,
                        size.height);
  return photo(centre).clone();
}

cv::Mat FlatImage(cv::Size size, int value) { return cv::Mat(size, CV_8UC1, cv::Scalar(value)); }

cv::Mat Warp(const cv::Mat& image, const cv::Matx33d& h) {
  cv::Mat warped;
  cv::warpPerspective(image, warped, cv::Mat(h), image.size(), cv::INTER_LINEAR, cv::BORDER_CONSTANT,
                      cv::Scalar(0));
  return warped;
}

cv::Matx33d TestHomography(cv::Size size, double angle_rad, double scale, double perspective) {
  const double cx = size.width / 2.0, cy = size.height / 2.0;
  const double c = scale * std::cos(angle_rad), s = scale * std::sin(angle_rad);
  const cv::Matx33d to_centre(1, 0, -cx, 0, 1, -cy, 0, 0, 1);
  const cv::Matx33d similarity(c, -s, 0, s, c, 0, perspective, 0, 1);
  const cv::Matx33d back(1, 0, cx, 0, 1, cy, 0, 0, 1);
  return back * similarity * to_centre;
}

}  // namespace robotd::test_support
