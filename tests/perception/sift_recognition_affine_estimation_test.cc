#include <gtest/gtest.h>

#include <random>

#include "perception/sift_recognition/affine_estimation.h"
#include "perception/support/point_correspondences.h"

namespace robotd::perception {
namespace {

const cv::Matx23d kPose(0.9, -0.35, 40, 0.2, 1.1, -15);

cv::Point2d Apply(const cv::Matx23d& a, cv::Point2d p) {
  return {a(0, 0) * p.x + a(0, 1) * p.y + a(0, 2), a(1, 0) * p.x + a(1, 1) * p.y + a(1, 2)};
}

// `inliers` points under kPose with `noise_px` Gaussian noise, then `outliers` random pairs.
std::vector<PointCorrespondence> Points(int inliers, int outliers, double noise_px, uint64_t seed) {
  const cv::Rect2d square(0, 0, 300, 300);
  return test_support::NoisyCorrespondences([](cv::Point2d m) { return Apply(kPose, m); }, inliers, outliers,
                                            noise_px, seed, square, square);
}

double MaxCornerError(const cv::Matx23d& a) {
  double worst = 0;
  for (const cv::Point2d p :
       {cv::Point2d(0, 0), cv::Point2d(300, 0), cv::Point2d(300, 300), cv::Point2d(0, 300)})
    worst = std::max(worst, cv::norm(Apply(a, p) - Apply(kPose, p)));
  return worst;
}

TEST(AffineEstimation, LeastSquaresRecoversAnExactPose) {
  const auto fit = FitAffineLeastSquares(Points(6, 0, 0, 1));
  ASSERT_TRUE(fit);
  EXPECT_LT(MaxCornerError(*fit), 1e-6);
}

TEST(AffineEstimation, CollinearOrTooFewPointsAreDegenerate) {
  std::vector<PointCorrespondence> line;
  for (int i = 0; i < 5; ++i) line.push_back({{i * 10.0, i * 5.0}, {i * 3.0, 1.0}});
  EXPECT_FALSE(FitAffineLeastSquares(line));
  EXPECT_FALSE(FitAffineLeastSquares(Points(2, 0, 0, 2)));
  EXPECT_FALSE(FitAffineIrls(line).valid);
  EXPECT_FALSE(FitAffineRansac(line).valid);
}

TEST(AffineEstimation, IrlsResistsTheOutliersLeftAfterTheHoughTransform) {
  const std::vector<PointCorrespondence> points = Points(30, 8, 0.5, 3);
  const auto plain = FitAffineLeastSquares(points);
  ASSERT_TRUE(plain);
  const AffineFit fit = FitAffineIrls(points);
  ASSERT_TRUE(fit.valid);
  EXPECT_LT(MaxCornerError(fit.affine), 2.0);
  EXPECT_GT(MaxCornerError(*plain), 2 * MaxCornerError(fit.affine));
  EXPECT_GE(fit.inliers.size(), 29u);
  EXPECT_LE(fit.inliers.size(), 32u);
}

TEST(AffineEstimation, RansacHandlesAMajorityOfOutliersAndIsRepeatable) {
  const std::vector<PointCorrespondence> points = Points(15, 30, 0.5, 4);
  RansacOptions options;
  options.max_iterations = 500;
  const AffineFit fit = FitAffineRansac(points, options);
  ASSERT_TRUE(fit.valid);
  EXPECT_LT(MaxCornerError(fit.affine), 3.0);
  EXPECT_GE(fit.inliers.size(), 14u);
  const AffineFit again = FitAffineRansac(points, options);
  EXPECT_EQ(again.inliers, fit.inliers);
  // IRLS started from the RANSAC pose refines it.
  const AffineFit refined = FitAffineIrls(points, {}, fit.affine);
  ASSERT_TRUE(refined.valid);
  EXPECT_LT(MaxCornerError(refined.affine), 3.0);
}

}  // namespace
}  // namespace robotd::perception
