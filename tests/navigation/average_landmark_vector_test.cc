#include "navigation/average_landmark_vector.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "core/atomic_file.h"
#include "navigation/support/synthetic_landmarks.h"
#include "support/error_of.h"

namespace robotd::navigation {
namespace average_landmark_vector_test {

using test_support::Landmark;
using test_support::LandmarksOnWalls;
using test_support::SignatureSeenFrom;

PlaceFeature At(double bearing_deg, double elevation_deg) {
  PlaceFeature feature;
  feature.bearing_rad = bearing_deg * M_PI / 180;
  feature.elevation_rad = elevation_deg * M_PI / 180;
  return feature;
}

PlaceSignature Of(std::vector<PlaceFeature> features) {
  PlaceSignature signature;
  signature.features = std::move(features);
  return signature;
}

double AngleErrorDeg(double a_rad, double b_rad) { return std::abs(WrapAngle(a_rad - b_rad)) * 180 / M_PI; }

TEST(AverageLandmarkVector, SymmetricConfigurationsAverageToZero) {
  // A regular polygon of landmarks around the robot: the unit vectors cancel (eq. 4.1).
  for (int n : {2, 3, 4, 7, 36}) {
    std::vector<PlaceFeature> features;
    for (int i = 0; i < n; ++i) features.push_back(At(10 + 360.0 * i / n, 0));
    const AverageLandmarkVector alv = ComputeAlv(Of(features), {});
    EXPECT_EQ(alv.feature_count, n);
    EXPECT_NEAR(cv::norm(alv.vector), 0, 1e-12) << n;
  }
  // Two landmarks 90 degrees apart: the mean of their unit vectors, length cos(45 deg).
  const AverageLandmarkVector two = ComputeAlv(Of({At(0, 0), At(90, 0)}), {});
  EXPECT_NEAR(two.vector[0], 0.5, 1e-12);
  EXPECT_NEAR(two.vector[1], 0.5, 1e-12);
  // Depth and elevation do not change a bearing's unit vector (no depth, flat world).
  const AverageLandmarkVector high = ComputeAlv(Of({At(30, 40), At(30, -20)}), {});
  EXPECT_NEAR(high.vector[0], std::cos(M_PI / 6), 1e-12);
  EXPECT_NEAR(high.vector[1], std::sin(M_PI / 6), 1e-12);
  EXPECT_EQ(ComputeAlv(PlaceSignature{}, {}).feature_count, 0);
  EXPECT_FALSE(ComputeAlv(PlaceSignature{}, {}).valid({}));
}

TEST(AverageLandmarkVector, HalfAndBandFiltersSelectByElevation) {
  const PlaceSignature signature = Of({At(0, -30), At(90, -5), At(180, 5), At(-90, 30), At(45, 0)});
  AlvOptions options;
  EXPECT_EQ(ComputeAlv(signature, options).feature_count, 5);
  options.filter = ElevationFilter::kLowerHalf;
  AverageLandmarkVector lower = ComputeAlv(signature, options);
  EXPECT_EQ(lower.feature_count, 2);
  EXPECT_NEAR(lower.vector[0], 0.5, 1e-12);  // (1,0) and (0,1) averaged
  EXPECT_NEAR(lower.vector[1], 0.5, 1e-12);
  options.filter = ElevationFilter::kUpperHalf;
  AverageLandmarkVector upper = ComputeAlv(signature, options);
  EXPECT_EQ(upper.feature_count, 2);
  EXPECT_NEAR(upper.vector[0], -0.5, 1e-12);
  EXPECT_NEAR(upper.vector[1], -0.5, 1e-12);
  options.filter = ElevationFilter::kAroundHorizon;
  options.band_half_width_rad = 10 * M_PI / 180;
  EXPECT_EQ(ComputeAlv(signature, options).feature_count, 3);
  options.band_half_width_rad = 35 * M_PI / 180;
  EXPECT_EQ(ComputeAlv(signature, options).feature_count, 5);
  for (auto name : {"full", "lower", "upper", "band"})
    EXPECT_EQ(ElevationFilterName(ParseElevationFilter(name)), name);
  EXPECT_THROW(ParseElevationFilter("middle"), std::invalid_argument);
}

TEST(AverageLandmarkVector, OptionsAreChecked) {
  AlvOptions options;
  options.band_half_width_rad = 0;
  EXPECT_THROW(ComputeAlv(PlaceSignature{}, options), std::invalid_argument);
  options = {};
  options.min_features = 0;
  EXPECT_THAT(test_support::ErrorOf<std::invalid_argument>([&] { options.Check(); }),
              ::testing::HasSubstr("AlvOptions.min_features"));
}

// Landmarks on the walls of a 4 m x 3.4 m room (the thesis' square room), home at a grid point:
// from every other grid point the home vector of eq. 4.3 points roughly home.
TEST(AverageLandmarkVector, HomeVectorPointsHomeInASquareRoom) {
  const std::vector<Landmark> landmarks = LandmarksOnWalls(4.0, 3.4, 600, 7);
  const drivers::Pose2D home{2.0, 1.7, 0};
  const HomeAlv home_alv = MakeHomeAlv(SignatureSeenFrom(landmarks, home), home.theta_rad, {});
  std::mt19937_64 random(3);
  std::uniform_real_distribution<double> heading(-M_PI, M_PI);
  double sum_error = 0;
  int count = 0;
  for (double x = 0.5; x <= 3.5; x += 0.5) {
    for (double y = 0.5; y <= 2.9; y += 0.6) {
      if (std::hypot(x - home.x_m, y - home.y_m) < 0.3) continue;
      const drivers::Pose2D pose{x, y, heading(random)};  // any heading: alignment by the compass
      const HomeVector vector = ComputeHomeVector(ComputeAlv(SignatureSeenFrom(landmarks, pose), {}),
                                                  home_alv, {AlignmentSource::kHeading, pose.theta_rad});
      // The true home direction in the robot frame.
      const double truth = std::atan2(home.y_m - y, home.x_m - x) - pose.theta_rad;
      const double error = AngleErrorDeg(vector.direction_rad(), truth);
      EXPECT_LT(error, 45) << "from " << x << ", " << y;
      sum_error += error;
      ++count;
    }
  }
  EXPECT_LT(sum_error / count, 15);
}

TEST(AverageLandmarkVector, VisualCompassAlignmentEqualsHeadingAlignment) {
  const std::vector<Landmark> landmarks = LandmarksOnWalls(4.0, 3.4, 300, 11);
  const drivers::Pose2D home{1.0, 1.0, 0.7};
  const drivers::Pose2D here{3.0, 2.5, -2.2};
  const HomeAlv home_alv = MakeHomeAlv(SignatureSeenFrom(landmarks, home), home.theta_rad, {});
  const AverageLandmarkVector current = ComputeAlv(SignatureSeenFrom(landmarks, here), {});
  const HomeVector by_heading =
      ComputeHomeVector(current, home_alv, {AlignmentSource::kHeading, here.theta_rad});
  // The visual compass gives the current frame's yaw relative to the home panorama's frame.
  const HomeVector by_yaw = ComputeHomeVector(
      current, home_alv, {AlignmentSource::kVisualCompass, here.theta_rad - home.theta_rad});
  EXPECT_NEAR(by_heading.robot_frame[0], by_yaw.robot_frame[0], 1e-12);
  EXPECT_NEAR(by_heading.robot_frame[1], by_yaw.robot_frame[1], 1e-12);
  const double truth = std::atan2(home.y_m - here.y_m, home.x_m - here.x_m) - here.theta_rad;
  EXPECT_LT(AngleErrorDeg(by_yaw.direction_rad(), truth), 30);
  // The yaw enters: a different yaw gives a different home vector.
  const HomeVector wrong = ComputeHomeVector(
      current, home_alv, {AlignmentSource::kVisualCompass, here.theta_rad - home.theta_rad + 1.0});
  EXPECT_GT(cv::norm(wrong.robot_frame - by_yaw.robot_frame), 1e-3);
}

TEST(AverageLandmarkVector, HomeAlvRoundTripsAndRejectsBrokenRecords) {
  HomeAlv home;
  home.alv.vector = {0.25, -0.125};
  home.alv.feature_count = 321;
  home.heading_rad = 1.5;
  home.options.filter = ElevationFilter::kAroundHorizon;
  home.options.band_half_width_rad = 0.3;
  home.options.min_features = 12;
  const std::string bytes = home.Encode();
  const HomeAlv back = HomeAlv::Decode(bytes, "node kitchen");
  EXPECT_EQ(back.alv.vector, home.alv.vector);
  EXPECT_EQ(back.alv.feature_count, 321);
  EXPECT_EQ(back.heading_rad, 1.5);
  EXPECT_EQ(back.options.filter, ElevationFilter::kAroundHorizon);
  EXPECT_EQ(back.options.band_half_width_rad, 0.3);
  EXPECT_EQ(back.options.min_features, 12);
  EXPECT_THROW(HomeAlv::Decode(bytes.substr(0, bytes.size() - 3), "node kitchen"), FileError);
  std::string foreign = bytes;
  foreign[0] ^= 0x55;
  EXPECT_THROW(HomeAlv::Decode(foreign, "node kitchen"), FileError);
  EXPECT_THROW(HomeAlv::Decode(bytes + "x", "node kitchen"), FileError);
}

}  // namespace average_landmark_vector_test
}  // namespace robotd::navigation
