#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "perception/features/sift_normalization.h"

namespace robotd::perception {
namespace {

double Norm(const std::vector<float>& v) {
  double sum = 0;
  for (float x : v) sum += static_cast<double>(x) * x;
  return std::sqrt(sum);
}

TEST(SiftNormalizationTest, UnitLengthWhenNothingExceedsTheClip) {
  std::vector<float> v(128, 3.0f);  // unit vector entries 1/sqrt(128) ~ 0.088 < 0.2
  NormalizeSiftDescriptor(v.data(), 128);
  EXPECT_NEAR(Norm(v), 1.0, 1e-6);
  EXPECT_NEAR(v[0], 1 / std::sqrt(128.0), 1e-6);
}

TEST(SiftNormalizationTest, LargeEntriesAreClippedAtPointTwoBeforeRenormalizing) {
  // One dominant gradient bin: unit vector (0.98.., 0.098.., ...) is clipped to 0.2 and renormalized.
  std::vector<float> v(128, 0.0f);
  v[0] = 10;
  for (int i = 1; i <= 4; ++i) v[i] = 1;
  NormalizeSiftDescriptor(v.data(), 128, 0.2f);
  const double unit_small = 1 / std::sqrt(104.0);  // 1 / ||(10,1,1,1,1)||
  const double clipped_norm = std::sqrt(0.04 + 4 * unit_small * unit_small);
  EXPECT_NEAR(v[0], 0.2 / clipped_norm, 1e-5);
  EXPECT_NEAR(v[1], unit_small / clipped_norm, 1e-5);
  EXPECT_NEAR(Norm(v), 1.0, 1e-6);
  EXPECT_FLOAT_EQ(v[5], 0);
}

TEST(SiftNormalizationTest, ZeroVectorStaysZero) {
  std::vector<float> v(128, 0.0f);
  NormalizeSiftDescriptor(v.data(), 128);
  EXPECT_EQ(Norm(v), 0.0);
}

TEST(SiftNormalizationTest, EveryRowOfAMatrixIsNormalized) {
  cv::Mat m(3, 128, CV_32F);
  cv::randu(m, 0, 1);
  m.at<float>(1, 7) = 100;
  const cv::Mat unit = m.row(1) / cv::norm(m.row(1));
  NormalizeSiftDescriptors(m);
  for (int r = 0; r < m.rows; ++r) EXPECT_NEAR(cv::norm(m.row(r)), 1.0, 1e-5);
  // Only the dominant entry was clipped: its ratio to any other entry is now 0.2 / unit[other].
  EXPECT_NEAR(m.at<float>(1, 7) / m.at<float>(1, 0), 0.2f / unit.at<float>(0, 0), 1e-2);
  EXPECT_NEAR(m.at<float>(1, 3) / m.at<float>(1, 0), unit.at<float>(0, 3) / unit.at<float>(0, 0), 1e-4);
}

}  // namespace
}  // namespace robotd::perception
