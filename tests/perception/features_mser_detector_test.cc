#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/imgproc.hpp>

#include "perception/features/detect_features.h"
#include "perception/features/internal/mser_detector.h"

namespace robotd::perception {
namespace {

TEST(MserDetectorTest, MomentsOfAFilledEllipseGiveQuarterSquaredSemiAxes) {
  std::vector<cv::Point> pixels;
  for (int y = 0; y < 200; ++y) {
    for (int x = 0; x < 200; ++x) {
      const double u = (x - 100) / 40.0, v = (y - 100) / 16.0;
      if (u * u + v * v <= 1) pixels.emplace_back(x, y);
    }
  }
  const internal::RegionMoments moments = internal::ComputeRegionMoments(pixels);
  EXPECT_NEAR(moments.mean.x, 100, 0.1);
  EXPECT_NEAR(moments.mean.y, 100, 0.1);
  EXPECT_NEAR(moments.covariance(0, 0), 40.0 * 40 / 4, 4);
  EXPECT_NEAR(moments.covariance(1, 1), 16.0 * 16 / 4, 1.5);
  EXPECT_NEAR(moments.covariance(0, 1), 0, 1);
}

TEST(MserDetectorTest, FrameIsTheMomentSquareRootScaledByTheMeasurementRegion) {
  internal::RegionMoments moments{{0, 0}, cv::Matx22d(9, 0, 0, 4)};
  const cv::Matx22f frame = internal::MserFrame(moments, 3.0);
  EXPECT_NEAR(frame(0, 0), 3, 1e-5);
  EXPECT_NEAR(frame(1, 1), 2, 1e-5);
  const cv::Matx22f larger = internal::MserFrame(moments, 6.0);
  EXPECT_NEAR(larger(0, 0), 6, 1e-5);
}

TEST(MserDetectorTest, ARotatedEllipticBlobGivesARegionAlignedWithIt) {
  cv::Mat image(160, 200, CV_8UC1, cv::Scalar(220));
  const double angle_deg = 30;
  cv::ellipse(image, cv::Point(100, 80), cv::Size(40, 14), angle_deg, 0, 360, cv::Scalar(30), cv::FILLED);
  const FeatureSet set = DetectFeatures(image, "M");
  ASSERT_FALSE(set.empty());
  bool found = false;
  for (const Feature& f : set.features) {
    if (cv::norm(f.position - cv::Point2f(100, 80)) > 2) continue;
    // With the default measurement scale 3 the ellipse matrix equals the region covariance:
    // eigenvalues a^2/4 and b^2/4, major axis along the drawn angle.
    cv::Matx21f eigenvalues;
    cv::Matx22f eigenvectors;
    cv::eigen(f.Ellipse(), eigenvalues, eigenvectors);
    if (std::abs(eigenvalues(0) - 400) > 60 || std::abs(eigenvalues(1) - 49) > 12) continue;
    const double major_deg = std::atan2(eigenvectors(0, 1), eigenvectors(0, 0)) * 180 / CV_PI;
    const double difference = std::fmod(std::abs(major_deg - angle_deg), 180.0);
    EXPECT_LT(std::min(difference, 180 - difference), 3.0);
    found = true;
  }
  EXPECT_TRUE(found) << "no MSER matched the drawn ellipse";
}

}  // namespace
}  // namespace robotd::perception
