// Cylindrical projection (eq. 3.1): where a pixel of the shot lands on the cylinder, the size of
// the cylinder image and its valid-area mask.
#include "navigation/cylindrical_projection.h"

#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/imgproc.hpp>

namespace robotd::navigation {
namespace cylindrical_projection_test {

cv::Point2d Centroid(const cv::Mat& grey) {
  const cv::Moments m = cv::moments(grey > 128, true);
  return {m.m10 / m.m00, m.m01 / m.m00};
}

TEST(CylindricalProjection, PixelsLandWhereEquation31SaysAndTheHorizonStays) {
  const double f = 400;
  cv::Mat shot(480, 640, CV_8UC1, cv::Scalar(0));
  const cv::Point dot(560, 80);  // up and to the right of the principal point (319.5, 239.5)
  cv::circle(shot, dot, 3, cv::Scalar(255), cv::FILLED);
  const ProjectedShot projected = ProjectToCylinder(shot, f);
  EXPECT_EQ(projected.image.rows, 480);
  EXPECT_NEAR(projected.image.cols, 2 * f * std::atan(319.5 / f) + 1, 1.0);
  const double x = dot.x - 319.5, y = dot.y - 239.5;
  const double theta = std::atan(x / f);
  const double v = y / std::sqrt(x * x + f * f);
  const cv::Point2d found = Centroid(projected.image);
  EXPECT_NEAR(found.x, projected.center_x_px + f * theta, 0.3);
  EXPECT_NEAR(found.y, projected.center_y_px + f * v, 0.3);
  // The angle and elevation the shot's own geometry gives that pixel.
  EXPECT_NEAR(projected.AngleOfColumn(found.x), -theta, 1e-3);
  EXPECT_NEAR(projected.ElevationOfRow(found.y), std::atan(-y / std::sqrt(x * x + f * f)), 1e-3);
}

TEST(CylindricalProjection, MaskCoversTheShotAndShrinksTowardsTheSides) {
  const cv::Mat shot(480, 640, CV_8UC3, cv::Scalar(90, 120, 150));
  const ProjectedShot projected = ProjectToCylinder(shot, 772.5);
  ASSERT_EQ(projected.mask.type(), CV_8U);
  const int centre = static_cast<int>(std::lround(projected.center_x_px));
  const int middle_rows = cv::countNonZero(projected.mask.col(centre));
  const int side_rows = cv::countNonZero(projected.mask.col(3));
  EXPECT_GE(middle_rows, 476);
  EXPECT_LT(side_rows, middle_rows - 20);  // cos(22.5 deg) of the height
  // Inside the mask the colour is the shot's.
  const cv::Scalar mean = cv::mean(projected.image, projected.mask);
  EXPECT_NEAR(mean[0], 90, 1);
  EXPECT_NEAR(mean[2], 150, 1);
}

TEST(CylindricalProjection, RejectsBadInput) {
  EXPECT_THROW(ProjectToCylinder(cv::Mat(), 500), std::invalid_argument);
  EXPECT_THROW(ProjectToCylinder(cv::Mat(10, 10, CV_8UC1), 0), std::invalid_argument);
}

}  // namespace cylindrical_projection_test
}  // namespace robotd::navigation
