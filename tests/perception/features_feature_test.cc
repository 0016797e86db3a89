#include "perception/features/feature.h"

#include <gtest/gtest.h>

#include <cmath>

namespace robotd::perception {
namespace {

void ExpectNear(const cv::Matx22f& a, const cv::Matx22f& b, float tolerance) {
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(a.val[i], b.val[i], tolerance) << "entry " << i;
}

TEST(FeatureTest, FromFrameDecomposesIntoScaleShapeAndOrientation) {
  const cv::Matx22f frame(6.0f, 1.5f, -2.0f, 3.0f);  // det = 21
  const Feature feature = FeatureFromFrame({10, 20}, frame, DetectorKind::kHessianAffine, 0.5f);
  EXPECT_NEAR(feature.scale, std::sqrt(21.0f), 1e-4);
  EXPECT_NEAR(cv::determinant(feature.shape), 1.0, 1e-5);
  EXPECT_FLOAT_EQ(feature.shape(0, 1), feature.shape(1, 0));
  ExpectNear(feature.Frame(), frame, 1e-4f);
  EXPECT_EQ(feature.detector, DetectorKind::kHessianAffine);
  EXPECT_FLOAT_EQ(feature.response, 0.5f);
  EXPECT_EQ(feature.position, cv::Point2f(10, 20));
}

TEST(FeatureTest, RotationOnlyFrameGivesIdentityShapeAndItsAngle) {
  const float angle = 0.7f;
  const cv::Matx22f frame =
      3.0f * cv::Matx22f(std::cos(angle), -std::sin(angle), std::sin(angle), std::cos(angle));
  const Feature feature = FeatureFromFrame({0, 0}, frame, DetectorKind::kDoG, 1);
  EXPECT_NEAR(feature.scale, 3.0f, 1e-5);
  EXPECT_NEAR(feature.orientation_rad, angle, 1e-5);
  ExpectNear(feature.shape, cv::Matx22f::eye(), 1e-5f);
}

TEST(FeatureTest, EllipseIsFrameTimesTransposeAndPositiveDefinite) {
  const Feature feature = FeatureFromFrame({0, 0}, cv::Matx22f(4, 1, 0.5f, 2), DetectorKind::kMser, 1);
  const cv::Matx22f ellipse = feature.Ellipse();
  ExpectNear(ellipse, feature.Frame() * feature.Frame().t(), 1e-4f);
  EXPECT_GT(ellipse(0, 0), 0);
  EXPECT_GT(cv::determinant(ellipse), 0);
}

TEST(FeatureTest, AppendAndOfDetectorKeepDescriptorRowsWithTheirFeatures) {
  auto make = [](DetectorKind kind, int count, float value) {
    FeatureSet set;
    for (int i = 0; i < count; ++i) {
      Feature f;
      f.detector = kind;
      f.response = value + static_cast<float>(i);
      set.features.push_back(f);
    }
    set.descriptors = cv::Mat(count, kSiftDimensions, CV_32F, cv::Scalar(value));
    return set;
  };
  FeatureSet all;
  all.Append(make(DetectorKind::kMser, 2, 1));
  all.Append(make(DetectorKind::kHarrisAffine, 3, 2));
  all.Append(FeatureSet{});
  ASSERT_EQ(all.size(), 5u);
  ASSERT_EQ(all.descriptors.rows, 5);
  EXPECT_TRUE(all.descriptors.isContinuous());
  EXPECT_FLOAT_EQ(all.descriptors.at<float>(1, 0), 1);
  EXPECT_FLOAT_EQ(all.descriptors.at<float>(2, 5), 2);

  const FeatureSet harris = all.OfDetector(DetectorKind::kHarrisAffine);
  ASSERT_EQ(harris.size(), 3u);
  EXPECT_EQ(harris.descriptors.rows, 3);
  EXPECT_FLOAT_EQ(harris.features[2].response, 4);
  EXPECT_FLOAT_EQ(harris.descriptors.at<float>(2, 127), 2);
  EXPECT_TRUE(all.OfDetector(DetectorKind::kDoG).empty());
}

TEST(FeatureTest, NamesAndLabelsFollowTheThesis) {
  EXPECT_EQ(DetectorLabel(DetectorKind::kMser), "M");
  EXPECT_EQ(DetectorLabel(DetectorKind::kHarrisAffine), "HA");
  EXPECT_EQ(DetectorLabel(DetectorKind::kHessianAffine), "HE");
  EXPECT_EQ(DetectorName(DetectorKind::kHessianLaplace), "Hessian-Laplace");
}

}  // namespace
}  // namespace robotd::perception
