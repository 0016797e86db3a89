#include "navigation/cylindrical_projection.h"

#include <cmath>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

namespace robotd::navigation {

double ProjectedShot::ElevationOfRow(double y_px) const {
  return std::atan(-(y_px - center_y_px) / focal_length_px);
}

ProjectedShot ProjectToCylinder(const cv::Mat& shot, double focal_length_px, double principal_x_px,
                                double principal_y_px) {
  if (shot.empty()) throw std::invalid_argument("ProjectToCylinder: empty image");
  if (!(focal_length_px > 0)) throw std::invalid_argument("ProjectToCylinder: focal length must be positive");
  const double f = focal_length_px;
  const double cx = principal_x_px >= 0 ? principal_x_px : (shot.cols - 1) / 2.0;
  const double cy = principal_y_px >= 0 ? principal_y_px : (shot.rows - 1) / 2.0;
  // Columns of the cylinder image span the angles of the shot's first and last column.
  const double theta_left = std::atan(-cx / f);
  const double theta_right = std::atan((shot.cols - 1 - cx) / f);
  const int width = static_cast<int>(std::floor(f * (theta_right - theta_left))) + 1;
  ProjectedShot projected;
  projected.focal_length_px = f;
  projected.center_x_px = -theta_left * f;
  projected.center_y_px = cy;

  // Inverse of eq. 3.1: x = f tan(theta), y = v sqrt(x^2 + f^2) = (v f) / cos(theta).
  cv::Mat map_x(shot.rows, width, CV_32F), map_y(shot.rows, width, CV_32F);
  for (int u = 0; u < width; ++u) {
    const double theta = (u - projected.center_x_px) / f;
    const double x = f * std::tan(theta);
    const double inverse_cos = 1 / std::cos(theta);
    for (int v = 0; v < shot.rows; ++v) {
      map_x.at<float>(v, u) = static_cast<float>(cx + x);
      map_y.at<float>(v, u) = static_cast<float>(cy + (v - cy) * inverse_cos);
    }
  }
  cv::remap(shot, projected.image, map_x, map_y, cv::INTER_LINEAR, cv::BORDER_CONSTANT, cv::Scalar::all(0));
  const cv::Mat inside(shot.size(), CV_8U, cv::Scalar(255));
  cv::remap(inside, projected.mask, map_x, map_y, cv::INTER_NEAREST, cv::BORDER_CONSTANT, cv::Scalar(0));
  // Bilinear samples along the border mix in the black outside: not part of the shot.
  cv::erode(projected.mask, projected.mask, cv::Mat(), cv::Point(-1, -1), 1, cv::BORDER_CONSTANT,
            cv::Scalar(0));
  return projected;
}

}  // namespace robotd::navigation
