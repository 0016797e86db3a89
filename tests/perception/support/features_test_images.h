#pragma once
// Small real and synthetic test images for the feature and matching tests (kept small so the
// tests stay fast under sanitizers).
#include <opencv2/core.hpp>
#include <string>

namespace robotd::test_support {

// A grey crop of an opencv-doc photo (ROBOTD_OPENCV_DATA_DIR), `size` pixels around its centre.
// Returns an empty matrix when the photo is missing.
cv::Mat PhotoCrop(const std::string& name, cv::Size size);

// A uniform grey image.
cv::Mat FlatImage(cv::Size size, int value = 128);

// `image` warped by the 3x3 homography `h` (CV_64F) into an image of the same size.
cv::Mat Warp(const cv::Mat& image, const cv::Matx33d& h);

// Rotation by angle_rad and isotropic scaling about the image centre, plus a mild perspective term.
cv::Matx33d TestHomography(cv::Size size, double angle_rad, double scale, double perspective);

}  // namespace robotd::test_support
