#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <utility>
#include <vector>

#include "perception/sift_recognition/hypothesis_heuristics.h"

namespace robotd::perception {
namespace hypothesis_heuristics_test {

const std::vector<cv::Point2f> kOutline{{0, 0}, {199, 0}, {199, 149}, {0, 149}};
const cv::Size kFrame(640, 480);

TEST(HypothesisHeuristics, AcceptsAPlausiblePose) {
  EXPECT_EQ(CheckPosePlausibility(cv::Matx23d(0.8, -0.2, 100, 0.2, 0.8, 50), kOutline, kFrame),
            HeuristicVerdict::kPlausible);
}

TEST(HypothesisHeuristics, RejectsImplausiblePoses) {
  EXPECT_EQ(CheckPosePlausibility(cv::Matx23d(-1, 0, 300, 0, 1, 0), kOutline, kFrame),
            HeuristicVerdict::kMirrored);
  EXPECT_EQ(CheckPosePlausibility(cv::Matx23d(1, 0, 0, 0, 0.2, 0), kOutline, kFrame),
            HeuristicVerdict::kScaleRatio);
  EXPECT_EQ(CheckPosePlausibility(cv::Matx23d(0.03, 0, 5, 0, 0.03, 5), kOutline, kFrame),
            HeuristicVerdict::kTooSmall);
  EXPECT_EQ(CheckPosePlausibility(cv::Matx23d(12, 0, 0, 0, 12, 0), kOutline, kFrame),
            HeuristicVerdict::kTooLarge);
  EXPECT_EQ(CheckPosePlausibility(cv::Matx23d(0.001, 0, 0, 0, 0.001, 0), kOutline, kFrame),
            HeuristicVerdict::kScaleRange);
  HeuristicOptions strict;
  strict.min_axis_scale_ratio = 0.9;
  EXPECT_EQ(CheckPosePlausibility(cv::Matx23d(1, 0, 0, 0, 0.8, 0), kOutline, kFrame, strict),
            HeuristicVerdict::kScaleRatio);
  EXPECT_EQ(HeuristicVerdictName(HeuristicVerdict::kMirrored), "mirrored");
}

std::vector<cv::Point2d> Square(double x, double y, double side) {
  return {{x, y}, {x + side, y}, {x + side, y + side}, {x, y + side}};
}

TEST(HypothesisHeuristics, RepeatedObjectsWithTooCloseCentresKeepTheStrongest) {
  const std::vector<PlacedHypothesis> hypotheses{
      {0, Square(100, 100, 100), 12},  // weaker duplicate of the next one
      {0, Square(110, 105, 100), 30},
      {0, Square(300, 100, 100), 8},  // a second instance of object 0
      {1, Square(105, 100, 100), 5},  // another object at the same place
  };
  EXPECT_EQ(SuppressRepeatedObjects(hypotheses), (std::vector<int>{1, 2, 3}));
}

TEST(HypothesisHeuristics, ANearDuplicateInsideAStrongerDetectionIsDropped) {
  // A second hypothesis with a handful of inliers on one part of the object: its centre is far
  // from the full detection's (beyond half the smaller diagonal) but it lies inside it.
  const std::vector<PlacedHypothesis> hypotheses{
      {0, Square(100, 100, 300), 80},
      {0, Square(300, 300, 90), 6},
      {0, Square(420, 100, 100), 7},  // beside it: another instance
  };
  EXPECT_EQ(SuppressRepeatedObjects(hypotheses), (std::vector<int>{0, 2}));
  HeuristicOptions lenient;
  lenient.max_overlap_fraction = 1.0;
  EXPECT_EQ(SuppressRepeatedObjects(hypotheses, lenient), (std::vector<int>{0, 2, 1}));
}

// Three matches at one spot (DoG's extra orientations, nested MSERs, several detectors on one
// blob) are one place; places are counted over the chosen indices only, up to `enough`.
cv::Matx22f FrameOf(double scale, double angle_rad, cv::Matx22f shape = cv::Matx22f::eye()) {
  const float c = static_cast<float>(std::cos(angle_rad)), s = static_cast<float>(std::sin(angle_rad));
  return static_cast<float>(scale) * shape * cv::Matx22f(c, -s, s, c);
}

TEST(HypothesisHeuristics, AgreeingFramesCheckOrientationAndScaleAgainstThePose) {
  const double deg = std::numbers::pi / 180;
  // A similarity pose: rotation 30 degrees, scale 2.
  const double c = 2 * std::cos(30 * deg), s = 2 * std::sin(30 * deg);
  const cv::Matx23d pose(c, -s, 100, s, c, 50);
  using Pair = std::pair<cv::Matx22f, cv::Matx22f>;
  const cv::Matx22f model = FrameOf(3, 10 * deg);
  const std::vector<Pair> exact{{model, FrameOf(6, 40 * deg)}};
  EXPECT_EQ(AgreeingFrames(pose, exact, 30 * deg, 2).size(), 1u);
  // 25 degrees and a factor 1.9 off still agree; 35 degrees or a factor 2.1 do not.
  EXPECT_EQ(AgreeingFrames(pose, std::vector<Pair>{{model, FrameOf(6 * 1.9, 65 * deg)}}, 30 * deg, 2).size(), 1u);
  EXPECT_EQ(AgreeingFrames(pose, std::vector<Pair>{{model, FrameOf(6, 75 * deg)}}, 30 * deg, 2).size(), 0u);
  EXPECT_EQ(AgreeingFrames(pose, std::vector<Pair>{{model, FrameOf(6, 5 * deg)}}, 30 * deg, 2).size(), 0u);
  EXPECT_EQ(AgreeingFrames(pose, std::vector<Pair>{{model, FrameOf(6 * 2.1, 40 * deg)}}, 30 * deg, 2).size(), 0u);
  EXPECT_EQ(AgreeingFrames(pose, std::vector<Pair>{{model, FrameOf(6 / 2.1, 40 * deg)}}, 30 * deg, 2).size(), 0u);
  // An anisotropic pose (a slant: x halved) and an affine-covariant feature that followed it
  // exactly: its frame is the pose times the model's, so it agrees whatever its orientation.
  const cv::Matx23d slant(0.5, 0, 0, 0, 1, 0);
  const cv::Matx22f model_region = FrameOf(4, 70 * deg);
  const cv::Matx22f followed = cv::Matx22f(0.5f, 0, 0, 1) * model_region;
  EXPECT_EQ(AgreeingFrames(slant, std::vector<Pair>{{model_region, followed}}, 5 * deg, 1.05).size(), 1u);
  // A mirrored residual (frame of negative determinant) never agrees.
  const cv::Matx22f mirrored = cv::Matx22f(-1, 0, 0, 1) * FrameOf(6, 40 * deg);
  EXPECT_EQ(AgreeingFrames(pose, std::vector<Pair>{{model, mirrored}}, 179 * deg, 100).size(), 0u);
  // Counting: two of three agree.
  const std::vector<Pair> three{{model, FrameOf(6, 40 * deg)}, {model, FrameOf(6, 130 * deg)},
                                {FrameOf(1, -20 * deg), FrameOf(2, 10 * deg)}};
  EXPECT_EQ(AgreeingFrames(pose, three, 30 * deg, 2), (std::vector<int>{0, 2}));
}

TEST(HypothesisHeuristics, DistinctFrameLocationsCountsPlacesNotMatches) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const std::vector<PointCorrespondence> points{
      {{0, 0}, {43, 258}}, {{1, 0}, {45, 263}}, {{2, 0}, {47, 261}}, {{3, 0}, {202, 126}},
      {{4, 0}, {202, 126}}, {{5, 0}, {400, 300}}, {{6, 0}, {nan, 5}}, {{7, 0}, {1e300, -1e300}}};
  const std::vector<int> clustered{0, 1, 2, 3, 4};
  EXPECT_EQ(DistinctFrameLocations(points, clustered, 8, 10), 2u);
  // 45,263 is 5.4 px from 43,258 (a place of its own), 47,261 is 2.8 px from 45,263.
  EXPECT_EQ(DistinctFrameLocations(points, clustered, 3, 10), 3u);
  EXPECT_EQ(DistinctFrameLocations(points, clustered, 0, 10), 5u);  // no merging
  EXPECT_EQ(DistinctFrameLocations(points, std::vector<int>{0, 3, 5}, 8, 10), 3u);
  EXPECT_EQ(DistinctFrameLocations(points, std::vector<int>{0, 3, 5}, 8, 2), 2u);  // stops at enough
  EXPECT_EQ(DistinctFrameLocations(points, std::vector<int>{6, 7, 5}, 8, 10), 2u);  // NaN skipped, huge kept
  EXPECT_EQ(DistinctFrameLocations(points, std::vector<int>{}, 8, 10), 0u);
  // Neighbours across a cell border (cells are radius-sized) are found; exactly one radius apart
  // is two places.
  const std::vector<PointCorrespondence> border{
      {{0, 0}, {7.9, 0}}, {{1, 0}, {8.1, 0}}, {{2, 0}, {8.05, -0.05}}, {{3, 0}, {100, 100}}, {{4, 0}, {108, 100}}};
  EXPECT_EQ(DistinctFrameLocations(border, std::vector<int>{0, 1}, 8, 10), 1u);
  EXPECT_EQ(DistinctFrameLocations(border, std::vector<int>{0, 2}, 8, 10), 1u);  // the diagonal cell
  EXPECT_EQ(DistinctFrameLocations(border, std::vector<int>{0, 3}, 8, 10), 2u);
  EXPECT_EQ(DistinctFrameLocations(border, std::vector<int>{3, 4}, 8, 10), 2u);  // exactly 8 px
}

}  // namespace
}  // namespace robotd::perception
