// The stitched panorama: shots placed by bearing, a darker shot's gain compensated, the seam
// blended, the circle wrapped, a thumbnail encoded.
#include "navigation/panorama_stitching.h"

#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <random>

namespace robotd::navigation {
namespace panorama_stitching_test {

constexpr double kFocal = 300;

// Two projected shots of a smooth random scene, b 120 px further left (tx = 120) and `b_gain` as
// bright.
Panorama TwoShots(double b_gain) {
  cv::Mat scene(200, 800, CV_8UC3);
  cv::randu(scene, cv::Scalar::all(60), cv::Scalar::all(200));
  cv::GaussianBlur(scene, scene, cv::Size(0, 0), 6);
  Panorama panorama;
  panorama.focal_length_px = kFocal;
  for (int left : {400, 280}) {
    ProjectedShot shot;
    shot.image = scene(cv::Rect(left, 0, 300, 200)).clone();
    shot.mask = cv::Mat(shot.image.size(), CV_8U, cv::Scalar(255));
    shot.focal_length_px = kFocal;
    shot.center_x_px = 149.5;
    shot.center_y_px = 99.5;
    panorama.projected.push_back(shot);
  }
  panorama.projected[1].image.convertTo(panorama.projected[1].image, -1, b_gain);
  ShotRegistration registration;
  registration.tx_px = 120;
  panorama.registrations.push_back(registration);
  panorama.placements = {{0.0, 0}, {120 / kFocal, 0}};
  return panorama;
}

TEST(PanoramaStitching, CompensatesGainAndBlendsTheSeam) {
  const Panorama panorama = TwoShots(0.7);
  const StitchedPanorama stitched = StitchPanorama(panorama);
  ASSERT_EQ(stitched.gains.size(), 2u);
  EXPECT_NEAR(stitched.gains[1] / stitched.gains[0], 1 / 0.7, 0.03);
  EXPECT_NEAR(stitched.gains[0] + stitched.gains[1], 2, 1e-9);
  EXPECT_EQ(stitched.image.cols, 300 + 120);
  EXPECT_EQ(stitched.image.rows, 200);
  // b (left part of the image) is as bright as a (right part) once compensated.
  const double left = cv::mean(stitched.image(cv::Rect(0, 0, 100, 200)))[0];
  const double right = cv::mean(stitched.image(cv::Rect(320, 0, 100, 200)))[0];
  EXPECT_NEAR(left / right, 1.0, 0.06);
  // No step across the overlap: neighbouring columns differ little anywhere.
  cv::Mat grey, columns;
  cv::cvtColor(stitched.image, grey, cv::COLOR_BGR2GRAY);
  cv::reduce(grey, columns, 0, cv::REDUCE_AVG, CV_64F);
  for (int x = 1; x < columns.cols; ++x)
    EXPECT_LT(std::abs(columns.at<double>(x) - columns.at<double>(x - 1)), 4) << x;
  // Without compensation the halves differ.
  PanoramaStitchingOptions options;
  options.gain_compensation = false;
  const StitchedPanorama raw = StitchPanorama(panorama, options);
  EXPECT_LT(
      cv::mean(raw.image(cv::Rect(0, 0, 100, 200)))[0] / cv::mean(raw.image(cv::Rect(320, 0, 100, 200)))[0],
      0.8);
}

TEST(PanoramaStitching, AClosedCircleWrapsAroundTheBack) {
  Panorama panorama = TwoShots(1.0);
  panorama.closes_circle = true;
  panorama.placements = {{M_PI - 0.1, 0}, {M_PI - 0.1 + 120 / kFocal, 0}};  // b crosses bearing pi
  const StitchedPanorama stitched = StitchPanorama(panorama);
  EXPECT_EQ(stitched.image.cols, static_cast<int>(std::lround(2 * M_PI * kFocal)));
  EXPECT_DOUBLE_EQ(stitched.left_bearing_rad, M_PI);
  // Both ends of the image have content (b wrapped), the middle does not.
  EXPECT_GT(cv::mean(stitched.image.col(2))[0], 20);
  EXPECT_GT(cv::mean(stitched.image.col(stitched.image.cols - 3))[0], 20);
  EXPECT_EQ(cv::mean(stitched.image.col(stitched.image.cols / 2))[0], 0);
  const std::string thumbnail = PanoramaThumbnail(stitched.image, 200);
  const cv::Mat decoded =
      cv::imdecode(std::vector<uchar>(thumbnail.begin(), thumbnail.end()), cv::IMREAD_COLOR);
  EXPECT_EQ(decoded.cols, 200);
}

}  // namespace panorama_stitching_test
}  // namespace robotd::navigation
