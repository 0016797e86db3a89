#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "perception/sift_recognition/sift_presets.h"
#include "support/error_of.h"

namespace robotd::perception {
namespace {

TEST(SiftPresets, Table52ConfigurationsByName) {
  EXPECT_EQ(SiftRecognitionPresetNames().size(), 8u);
  for (int i = 1; i <= 6; ++i) {
    const SiftRecognizerOptions options = SiftRecognitionPreset("config" + std::to_string(i));
    EXPECT_FLOAT_EQ(options.distance_ratio, 0.8f);
    EXPECT_TRUE(options.hough.non_maxima_suppression);
    EXPECT_EQ(options.search.kind, NeighborSearchKind::kKdForest);
  }
  const SiftRecognizerOptions config1 = SiftRecognitionPreset("config1");
  EXPECT_EQ(config1.detectors, "D");  // SURF is not available: DoG in its place
  EXPECT_EQ(config1.min_matches, 5);
  EXPECT_FALSE(config1.use_ransac);
  EXPECT_FALSE(config1.use_heuristics);
  const SiftRecognizerOptions config2 = SiftRecognitionPreset("config2");
  EXPECT_EQ(config2.min_matches, 3);
  EXPECT_TRUE(config2.use_ransac);
  EXPECT_TRUE(config2.use_heuristics);
  EXPECT_EQ(SiftRecognitionPreset("config3").min_matches, 10);
  EXPECT_TRUE(SiftRecognitionPreset("config4").use_ransac);
  EXPECT_EQ(SiftRecognitionPreset("config5").min_matches, 5);
  const SiftRecognizerOptions config6 = SiftRecognitionPreset("config6");
  EXPECT_EQ(config6.detectors, "HEL");
  EXPECT_EQ(config6.min_matches, 10);
  EXPECT_NE(DescribeSiftPreset("config1").find("for SURF"), std::string::npos);
  // Issue 18: DoG + Hessian-Affine for viewpoint changes; every preset refines the homography.
  const SiftRecognizerOptions viewpoint = SiftRecognitionPreset("viewpoint");
  EXPECT_EQ(viewpoint.detectors, "D+HE");
  EXPECT_TRUE(viewpoint.homography.enabled);
  EXPECT_TRUE(config1.homography.enabled);
  EXPECT_TRUE(config1.frame_adaptation.enabled);
}

TEST(SiftPresets, UnknownNameListsTheKnownOnes) {
  EXPECT_THAT(test_support::ErrorOf<std::invalid_argument>([&] { SiftRecognitionPreset("config7"); }),
              ::testing::HasSubstr("config6"));
}

}  // namespace
}  // namespace robotd::perception
