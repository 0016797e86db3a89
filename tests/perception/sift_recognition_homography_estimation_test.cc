#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <random>

#include "perception/sift_recognition/homography_estimation.h"
#include "perception/support/point_correspondences.h"
#include "support/error_of.h"

namespace robotd::perception {
namespace homography_estimation_test {

// A strongly slanted poster: the far side is a third shorter than the near one.
const cv::Matx33d kTruth(0.9, 0.05, 40, 0.12, 1.05, 20, 0.0011, 0.0001, 1);
const std::vector<cv::Point2f> kOutline{{0, 0}, {300, 0}, {300, 200}, {0, 200}};

cv::Point2d Map(const cv::Matx33d& h, cv::Point2d p) { return *ProjectPoint(h, p); }

// Matches spread over the outline with pixel noise, plus `outliers` random ones.
std::vector<PointCorrespondence> Matches(int inliers, int outliers, double noise_px, uint64_t seed,
                                         double spread = 1.0) {
  return test_support::NoisyCorrespondences(
      [](cv::Point2d model) { return Map(kTruth, model); }, inliers, outliers, noise_px, seed,
      cv::Rect2d(0, 0, 300 * spread, 200 * spread), cv::Rect2d(0, 0, 500, 500));
}

double MaxCornerError(const cv::Matx33d& h) {
  double worst = 0;
  for (const cv::Point2f& c : kOutline) worst = std::max(worst, cv::norm(Map(h, c) - Map(kTruth, c)));
  return worst;
}

// The least-squares affine of the inliers: what the affine/IRLS stage reports.
cv::Matx23d AffineOf(const std::vector<PointCorrespondence>& points, int inliers) {
  return *FitAffineLeastSquares(std::span(points).first(inliers));
}

TEST(HomographyEstimation, LeastSquaresRecoversAnExactHomography) {
  const std::vector<PointCorrespondence> points = Matches(20, 0, 0, 1);
  const std::optional<cv::Matx33d> h = FitHomographyLeastSquares(points);
  ASSERT_TRUE(h);
  EXPECT_LT(MaxCornerError(*h), 1e-6);
}

TEST(HomographyEstimation, LeastSquaresRejectsCollinearAndTooFewPoints) {
  std::vector<PointCorrespondence> line;
  for (int i = 0; i < 10; ++i) line.push_back({{10.0 * i, 5.0 * i}, Map(kTruth, {10.0 * i, 5.0 * i})});
  EXPECT_FALSE(FitHomographyLeastSquares(line));
  const std::vector<PointCorrespondence> three = Matches(3, 0, 0, 2);
  EXPECT_FALSE(FitHomographyLeastSquares(three));
}

TEST(HomographyEstimation, IrlsIgnoresOutliers) {
  const std::vector<PointCorrespondence> points = Matches(60, 25, 0.5, 3);
  HomographyIrlsOptions options;
  options.inlier_threshold_px = 3;
  const HomographyFit fit = FitHomographyIrls(points, options, AffineAsHomography(AffineOf(points, 60)));
  ASSERT_TRUE(fit.valid);
  EXPECT_LT(MaxCornerError(fit.homography), 1.0);
  EXPECT_GE(fit.inliers.size(), 58u);
}

TEST(HomographyEstimation, RefinementBeatsTheAffineOnAPerspectiveView) {
  const std::vector<PointCorrespondence> points = Matches(80, 30, 0.5, 4);
  const cv::Matx23d affine = AffineOf(points, 80);
  EXPECT_GT(MaxCornerError(AffineAsHomography(affine)), 5.0);  // the affine's corners are off
  const HomographyRefinement refined = RefineHomography(points, affine, kOutline, 3.0);
  ASSERT_EQ(refined.verdict, HomographyVerdict::kUsed) << HomographyVerdictName(refined.verdict);
  EXPECT_LT(MaxCornerError(refined.fit.homography), 1.0);
  EXPECT_GT(static_cast<int>(refined.fit.inliers.size()), refined.affine_inliers);
}

TEST(HomographyEstimation, RefinementKeepsTheAffineWhenSupportIsNarrowOrThin) {
  // Matches on the top-left 20% x 20% corner only: 4% of the outline.
  const std::vector<PointCorrespondence> corner = Matches(40, 0, 0.5, 5, 0.2);
  EXPECT_EQ(RefineHomography(corner, AffineOf(corner, 40), kOutline, 3.0).verdict,
            HomographyVerdict::kNarrowSupport);
  const std::vector<PointCorrespondence> few = Matches(6, 0, 0.5, 6);
  EXPECT_EQ(RefineHomography(few, AffineOf(few, 6), kOutline, 3.0).verdict,
            HomographyVerdict::kTooFewInliers);
  HomographyRefinementOptions off;
  off.enabled = false;
  EXPECT_EQ(RefineHomography(few, AffineOf(few, 6), kOutline, 3.0, off).verdict,
            HomographyVerdict::kDisabled);
}

TEST(HomographyEstimation, RefinementOfAnAffineViewStaysAffine) {
  // Pure affine data: the homography may be used but must not move the corners.
  const cv::Matx23d affine(0.8, -0.2, 50, 0.25, 0.7, 30);
  std::mt19937_64 random(7);
  std::uniform_real_distribution<double> x(0, 300), y(0, 200);
  std::normal_distribution<double> noise(0, 0.5);
  std::vector<PointCorrespondence> points;
  for (int i = 0; i < 80; ++i) {
    const cv::Point2d m(x(random), y(random));
    points.push_back(
        {m, cv::Point2d(affine(0, 0) * m.x + affine(0, 1) * m.y + affine(0, 2) + noise(random),
                        affine(1, 0) * m.x + affine(1, 1) * m.y + affine(1, 2) + noise(random))});
  }
  const HomographyRefinement refined = RefineHomography(points, affine, kOutline, 3.0);
  if (refined.verdict == HomographyVerdict::kUsed) {
    for (const cv::Point2f& c : kOutline) {
      const cv::Point2d expected(affine(0, 0) * c.x + affine(0, 1) * c.y + affine(0, 2),
                                 affine(1, 0) * c.x + affine(1, 1) * c.y + affine(1, 2));
      EXPECT_LT(cv::norm(Map(refined.fit.homography, c) - expected), 1.0);
    }
  } else {
    EXPECT_EQ(refined.verdict, HomographyVerdict::kNotBetter);
  }
}

TEST(HomographyEstimation, OptionsCheckNamesTheField) {
  HomographyRefinementOptions options;
  options.min_inliers = 3;
  EXPECT_THAT(test_support::CheckErrorOf(options),
              ::testing::HasSubstr("HomographyRefinementOptions.min_inliers"));
  options = {};
  options.irls.tukey_constant = 0;
  EXPECT_THROW(options.Check(), std::invalid_argument);
  EXPECT_EQ(HomographyVerdictName(HomographyVerdict::kUsed), "homography");
}

}  // namespace homography_estimation_test
}  // namespace robotd::perception
