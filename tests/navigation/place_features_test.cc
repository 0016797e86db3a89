// Place features: bearings and elevations from the shot placement, a region seen by two
// neighbouring shots kept once, regions on the projected border dropped.
#include "navigation/place_features.h"

#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/imgproc.hpp>

#include "perception/features/detect_features.h"

namespace robotd::navigation {
namespace place_features_test {

constexpr double kFocal = 500;

ProjectedShot Blank() {
  ProjectedShot shot;
  shot.image = cv::Mat(400, 400, CV_8UC1, cv::Scalar(0));
  shot.mask = cv::Mat(shot.image.size(), CV_8U, cv::Scalar(255));
  shot.focal_length_px = kFocal;
  shot.center_x_px = 199.5;
  shot.center_y_px = 199.5;
  return shot;
}

perception::FeatureSet At(const std::vector<cv::Point2f>& positions) {
  perception::FeatureSet set;
  set.descriptors =
      cv::Mat(static_cast<int>(positions.size()), perception::kSiftDimensions, CV_32F, cv::Scalar(0));
  for (size_t i = 0; i < positions.size(); ++i) {
    perception::Feature feature;
    feature.position = positions[i];
    feature.scale = 3;
    feature.detector = perception::DetectorKind::kHessianAffine;
    set.features.push_back(feature);
    set.descriptors.at<float>(static_cast<int>(i), 0) = static_cast<float>(i + 1);
  }
  return set;
}

TEST(PlaceFeatures, ARegionInTheOverlapIsKeptOnceWithItsBearing) {
  // Shot b's axis is 0.3 rad left of a's: point_a.x = point_b.x + 150.
  const std::vector<ProjectedShot> shots = {Blank(), Blank()};
  const std::vector<ShotPlacement> placements = {{0.0, 0}, {0.3, 0}};
  // The same region at a's x = 120 and b's x = 270 (bearing 0.159 rad, nearer to b's axis at 0.3?
  // no: |0.159 - 0| = 0.159 > |0.159 - 0.3| = 0.141, so b keeps it), plus one region only a sees
  // and one only b sees.
  const perception::FeatureSet in_a = At({{120.0f, 100.0f}, {390.0f, 199.5f}});
  const perception::FeatureSet in_b = At({{270.0f, 100.0f}, {10.0f, 199.5f}});
  PlaceSignatureStats stats;
  const PlaceSignature signature =
      BuildPlaceSignature(shots, {in_a, in_b}, placements, "HE", -M_PI, M_PI, &stats);
  EXPECT_EQ(stats.features_detected, 4);
  EXPECT_EQ(stats.duplicates_dropped, 1);
  ASSERT_EQ(signature.size(), 3u);
  ASSERT_EQ(signature.descriptors.rows, 3);
  EXPECT_EQ(signature.detectors, "HE");
  EXPECT_DOUBLE_EQ(signature.focal_length_px, kFocal);
  int shared = 0;
  for (size_t i = 0; i < signature.size(); ++i) {
    const PlaceFeature& feature = signature.features[i];
    if (std::abs(feature.bearing_rad - (199.5 - 120) / kFocal) < 1e-9) {
      ++shared;
      EXPECT_NEAR(feature.elevation_rad, std::atan(99.5 / kFocal), 1e-9);  // above the horizon
    }
    EXPECT_EQ(feature.detector, perception::DetectorKind::kHessianAffine);
  }
  EXPECT_EQ(shared, 1);
  // a's rightmost region: bearing -(390 - 199.5) / f; b's leftmost: 0.3 + (199.5 - 10) / f.
  EXPECT_NEAR(signature.features[0].bearing_rad, -(390 - 199.5) / kFocal, 1e-9);
  EXPECT_NEAR(signature.features.back().bearing_rad, 0.3 + (199.5 - 10) / kFocal, 1e-9);
  EXPECT_NEAR(signature.features.back().elevation_rad, 0, 1e-9);
  // Descriptor rows follow their features (a's row 0 was dropped; row 2 is b's row 1).
  EXPECT_FLOAT_EQ(signature.descriptors.at<float>(2, 0), 2.0f);
}

TEST(PlaceFeatures, BearingsWrapAcrossTheBack) {
  const std::vector<ProjectedShot> shots = {Blank()};
  const PlaceSignature signature =
      BuildPlaceSignature(shots, {At({{50.0f, 199.5f}})}, {{M_PI - 0.1, 0}}, "HE", -M_PI, M_PI);
  ASSERT_EQ(signature.size(), 1u);
  EXPECT_NEAR(signature.features[0].bearing_rad, M_PI - 0.1 + 149.5 / kFocal - 2 * M_PI, 1e-9);
}

TEST(PlaceFeatures, RegionsOnTheProjectedBorderAreDropped) {
  // A bright square whose corners lie inside the shot, and the shot's own black surround: only
  // regions away from the surround survive.
  ProjectedShot shot = Blank();
  shot.image.setTo(cv::Scalar(128));
  shot.mask.setTo(0);
  shot.mask(cv::Rect(40, 40, 320, 320)).setTo(255);
  shot.image.setTo(0, shot.mask == 0);
  cv::rectangle(shot.image, cv::Rect(150, 150, 100, 100), cv::Scalar(255), cv::FILLED);
  const perception::FeatureSet all = perception::DetectFeatures(shot.image, "HA", {});
  const perception::FeatureSet kept =
      DetectShotFeatures(shot, perception::ParseDetectorCombination("HA"), {});
  EXPECT_LT(kept.size(), all.size());
  ASSERT_FALSE(kept.empty());
  for (const perception::Feature& feature : kept.features) {
    EXPECT_GT(feature.position.x, 40 + 1.5 * feature.scale - 1);
    EXPECT_LT(feature.position.x, 360 - 1.5 * feature.scale + 1);
  }
}

}  // namespace place_features_test
}  // namespace robotd::navigation
