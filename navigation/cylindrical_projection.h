#pragma once
// Projection of a perspective shot onto the cylinder of radius f around the pan axis (eq. 3.1):
//   theta = atan(x / f),  v = y / sqrt(x^2 + f^2),
// with (x, y) the pixel relative to the principal point. The cylinder image keeps f as its
// radius in pixels (Shum and Szeliski 1997), so one column is 1/f rad and one row 1/f of height.
#include <opencv2/core.hpp>

namespace robotd::navigation {

struct ProjectedShot {
  cv::Mat image;  // cylinder image, same type as the shot
  cv::Mat mask;   // CV_8U, 255 where the cylinder pixel comes from inside the shot
  double focal_length_px = 0;
  double center_x_px = 0;  // column of theta = 0 (the shot's optical axis)
  double center_y_px = 0;  // row of v = 0 (the optical horizon at tilt 0)

  // Angle of a cylinder column from the optical axis, positive to the left (as pan), eq. 3.1.
  double AngleOfColumn(double x_px) const { return -(x_px - center_x_px) / focal_length_px; }
  // Elevation of a cylinder row: tan(elevation) = v, positive up.
  double ElevationOfRow(double y_px) const;
};

// Projects `shot` (principal point at the image centre when negative). The cylinder image is
// 2 f atan(w / 2f) columns wide and as tall as the shot. Throws std::invalid_argument for an
// empty image or a non-positive focal length.
ProjectedShot ProjectToCylinder(const cv::Mat& shot, double focal_length_px, double principal_x_px = -1,
                                double principal_y_px = -1);

}  // namespace robotd::navigation
