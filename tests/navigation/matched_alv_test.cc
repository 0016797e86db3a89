#include "navigation/matched_alv.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "navigation/support/synthetic_landmarks.h"
#include "support/error_of.h"

namespace robotd::navigation {
namespace matched_alv_test {

using test_support::Landmark;
using test_support::LandmarksOnWalls;
using test_support::CheckErrorOf;
using test_support::SignatureSeenFrom;

// Every landmark gets one random unit descriptor, the same from every place, so the matcher pairs
// each landmark with itself.
PlaceSignature WithDescriptors(PlaceSignature signature, uint64_t seed = 7) {
  std::mt19937_64 random(seed);
  std::normal_distribution<float> gauss;
  for (int row = 0; row < signature.descriptors.rows; ++row) {
    for (int col = 0; col < signature.descriptors.cols; ++col)
      signature.descriptors.at<float>(row, col) = std::abs(gauss(random));
    cv::normalize(signature.descriptors.row(row), signature.descriptors.row(row));
  }
  return signature;
}

PlaceSignature Seen(const std::vector<Landmark>& landmarks, double x, double y, double theta = 0) {
  return WithDescriptors(SignatureSeenFrom(landmarks, {x, y, theta}));
}

double AngleErrorDeg(double a_rad, double b_rad) { return std::abs(WrapAngle(a_rad - b_rad)) * 180 / M_PI; }

// Every landmark counts (the defaults keep a band around the horizon), no consensus filter.
MatchedAlvOptions AllLandmarks() {
  MatchedAlvOptions options;
  options.alv.filter = ElevationFilter::kFull;
  options.consensus_filter = false;
  return options;
}

TEST(MatchedAlv, DefaultsAreTheTunedSetting) {
  const MatchedAlvOptions options;
  EXPECT_EQ(options.alv.filter, ElevationFilter::kAroundHorizon);
  EXPECT_NEAR(options.alv.band_half_width_rad, 20 * M_PI / 180, 1e-12);
  EXPECT_TRUE(options.consensus_filter);
  EXPECT_EQ(options.min_matches, 5);
  EXPECT_NO_THROW(options.Check());
}

TEST(MatchedAlv, PointsHomeInARoomOfLandmarks) {
  const std::vector<Landmark> landmarks = LandmarksOnWalls(6, 5, 200, 3);
  const IndexedPlace home(Seen(landmarks, 3, 2.5), {});
  const MatchedAlvOptions options = AllLandmarks();
  for (const cv::Point2d& start : {cv::Point2d(1, 1), cv::Point2d(5, 4), cv::Point2d(4.5, 1.5)}) {
    const IndexedPlace current(Seen(landmarks, start.x, start.y), {});
    const MatchedHomeVector vector = ComputeMatchedHomeVector(current, home, 0, options);
    ASSERT_TRUE(vector.valid);
    EXPECT_EQ(vector.matches, 200);
    EXPECT_EQ(vector.consensus, 200);
    const double truth = std::atan2(2.5 - start.y, 3 - start.x);
    EXPECT_LT(AngleErrorDeg(vector.vector.direction_rad(), truth), 15) << start;
  }
}

TEST(MatchedAlv, TheAnisotropyCorrectionHelpsWhenLandmarksClusterInOneDirection) {
  // Landmarks on one wall only: the plain average turns the home vector towards the wall's
  // normal; M^-1 turns it back.
  std::vector<Landmark> wall;
  for (int i = 0; i < 60; ++i) wall.push_back({{-3.0 + 0.1 * i, 6.0}, 0.5 + 0.02 * i});
  const IndexedPlace home(Seen(wall, 0, 0), {});
  const IndexedPlace current(Seen(wall, -1, -0.5), {});
  const double truth = std::atan2(0.5, 1.0);
  MatchedAlvOptions plain = AllLandmarks();
  plain.correct_anisotropy = false;
  const MatchedHomeVector uncorrected = ComputeMatchedHomeVector(current, home, 0, plain);
  const MatchedHomeVector corrected = ComputeMatchedHomeVector(current, home, 0, AllLandmarks());
  ASSERT_TRUE(uncorrected.valid && corrected.valid);
  const double plain_error = AngleErrorDeg(uncorrected.vector.direction_rad(), truth);
  const double corrected_error = AngleErrorDeg(corrected.vector.direction_rad(), truth);
  EXPECT_GT(plain_error, 20);
  EXPECT_LT(corrected_error, plain_error / 2) << plain_error;
}

TEST(MatchedAlv, HeadingAlignmentGivesTheSameWorldDirection) {
  const std::vector<Landmark> landmarks = LandmarksOnWalls(6, 5, 150, 5);
  const IndexedPlace home(Seen(landmarks, 3, 2.5, 0.4), {});
  const IndexedPlace current(Seen(landmarks, 1, 4, -1.1), {});
  // b_home = b_current + (current heading - home heading).
  const MatchedHomeVector vector = ComputeMatchedHomeVector(current, home, -1.1 - 0.4, AllLandmarks());
  ASSERT_TRUE(vector.valid);
  const double world = vector.vector.direction_rad() - 1.1;  // robot frame -> world
  EXPECT_LT(AngleErrorDeg(world, std::atan2(2.5 - 4, 3 - 1)), 15);
}

TEST(MatchedAlv, TheConsensusFilterDropsWrongMatches) {
  // Landmarks all around; from the current place a third of them are swapped for a mirror
  // image of themselves (the same descriptor seen at the opposite bearing): wrong matches that
  // pull the plain average far off.
  const std::vector<Landmark> landmarks = LandmarksOnWalls(6, 5, 120, 11);
  const IndexedPlace home(Seen(landmarks, 3, 2.5), {});
  PlaceSignature seen = Seen(landmarks, 1.5, 1.5);
  for (size_t i = 0; i < seen.features.size(); i += 3)
    seen.features[i].bearing_rad = WrapAngle(seen.features[i].bearing_rad + M_PI * 0.8);
  const IndexedPlace current(seen, {});
  const double truth = std::atan2(1.0, 1.5);
  MatchedAlvOptions all = AllLandmarks();
  all.max_bearing_change_rad = M_PI;
  MatchedAlvOptions filtered = all;
  filtered.consensus_filter = true;
  const MatchedHomeVector unfiltered = ComputeMatchedHomeVector(current, home, 0, all);
  const MatchedHomeVector kept = ComputeMatchedHomeVector(current, home, 0, filtered);
  ASSERT_TRUE(unfiltered.valid && kept.valid);
  EXPECT_EQ(unfiltered.consensus, unfiltered.matches);
  EXPECT_EQ(kept.matches, 120);
  EXPECT_LE(kept.consensus, 85);  // the 40 wrong ones, but for a few whose arc still holds home
  EXPECT_GE(kept.consensus, 75);  // the 80 right ones, but for noise
  EXPECT_LT(AngleErrorDeg(kept.vector.direction_rad(), truth),
            AngleErrorDeg(unfiltered.vector.direction_rad(), truth));
  EXPECT_LT(AngleErrorDeg(kept.vector.direction_rad(), truth), 15);
}

TEST(MatchedAlv, TooFewMatchesIsNoHomeVector) {
  const std::vector<Landmark> landmarks = LandmarksOnWalls(6, 5, 5, 2);  // five landmarks
  const IndexedPlace home(Seen(landmarks, 3, 2.5), {});
  const IndexedPlace current(Seen(landmarks, 2, 2), {});
  MatchedAlvOptions six = AllLandmarks();
  six.min_matches = 6;
  const MatchedHomeVector vector = ComputeMatchedHomeVector(current, home, 0, six);
  EXPECT_FALSE(vector.valid);
  EXPECT_EQ(vector.matches, 5);
  EXPECT_TRUE(ComputeMatchedHomeVector(current, home, 0, AllLandmarks()).valid);  // 5 suffice
}

TEST(MatchedAlv, OptionsNameTheirField) {
  MatchedAlvOptions options;
  options.min_matches = 1;
  EXPECT_THAT(CheckErrorOf(options), ::testing::HasSubstr("min_matches"));
  options = {};
  options.max_bearing_change_rad = 0;
  EXPECT_THAT(CheckErrorOf(options), ::testing::HasSubstr("max_bearing_change_rad"));
  options = {};
  options.consensus_tolerance_rad = 1;
  EXPECT_THAT(CheckErrorOf(options), ::testing::HasSubstr("consensus_tolerance_rad"));
  options = {};
  options.regularization = 0;
  EXPECT_THAT(CheckErrorOf(options), ::testing::HasSubstr("regularization"));
}

}  // namespace matched_alv_test
}  // namespace robotd::navigation
