#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "perception/features/detect_features.h"
#include "perception/features/image_input.h"
#include "perception/support/features_test_images.h"
#include "support/error_of.h"

namespace robotd::perception {
namespace {

const DetectorKind kAllKinds[] = {DetectorKind::kDoG,           DetectorKind::kMser,
                                  DetectorKind::kHarrisAffine,  DetectorKind::kHessianAffine,
                                  DetectorKind::kHarrisLaplace, DetectorKind::kHessianLaplace};

cv::Mat Textured() { return test_support::PhotoCrop("graf1.png", {200, 160}); }

class DetectFeaturesTest : public ::testing::TestWithParam<DetectorKind> {};

TEST_P(DetectFeaturesTest, FindsRegionsOnATexturedImageAndFewOnAFlatOne) {
  const cv::Mat textured = Textured();
  ASSERT_FALSE(textured.empty()) << "opencv-doc photos missing in " << ROBOTD_OPENCV_DATA_DIR;
  const FeatureSet on_texture = DetectFeatures(textured, {GetParam()});
  EXPECT_GE(on_texture.size(), 15u) << DetectorName(GetParam());
  const FeatureSet on_flat = DetectFeatures(test_support::FlatImage(textured.size()), {GetParam()});
  EXPECT_LE(on_flat.size(), 2u) << DetectorName(GetParam());
  for (const Feature& f : on_texture.features) EXPECT_EQ(f.detector, GetParam());
}

TEST_P(DetectFeaturesTest, RegionsAreWellFormedAndDescriptorsNormalized) {
  const cv::Mat textured = Textured();
  ASSERT_FALSE(textured.empty());
  const FeatureSet set = DetectFeatures(textured, {GetParam()});
  ASSERT_EQ(set.descriptors.rows, static_cast<int>(set.size()));
  ASSERT_EQ(set.descriptors.cols, kSiftDimensions);
  ASSERT_EQ(set.descriptors.type(), CV_32FC1);
  EXPECT_TRUE(set.descriptors.isContinuous());
  for (size_t i = 0; i < set.size(); ++i) {
    const Feature& f = set.features[i];
    EXPECT_GE(f.position.x, -1);
    EXPECT_LE(f.position.x, textured.cols);
    EXPECT_GE(f.position.y, -1);
    EXPECT_LE(f.position.y, textured.rows);
    EXPECT_GT(f.scale, 0);
    EXPECT_TRUE(std::isfinite(f.response) && std::isfinite(f.orientation_rad));
    // Affine shape: symmetric positive definite with unit determinant.
    EXPECT_FLOAT_EQ(f.shape(0, 1), f.shape(1, 0));
    EXPECT_GT(f.shape(0, 0), 0);
    EXPECT_GT(f.shape(1, 1), 0);
    EXPECT_NEAR(cv::determinant(f.shape), 1.0, 1e-3);
    const cv::Mat row = set.descriptors.row(static_cast<int>(i));
    EXPECT_NEAR(cv::norm(row), 1.0, 1e-4) << "row " << i;
    double low = 0, high = 0;
    cv::minMaxLoc(row, &low, &high);
    EXPECT_GE(low, 0);
  }
}

INSTANTIATE_TEST_SUITE_P(EveryDetector, DetectFeaturesTest, ::testing::ValuesIn(kAllKinds),
                         [](const auto& info) {
                           std::string name(DetectorName(info.param));
                           name.erase(std::remove(name.begin(), name.end(), '-'), name.end());
                           return name;
                         });

double Anisotropy(const cv::Matx22f& shape) {
  cv::Matx21f eigenvalues;
  cv::eigen(shape, eigenvalues);
  return eigenvalues(0) / eigenvalues(1);
}

TEST(DetectFeaturesShapeTest, AffineDetectorsAdaptShapesLaplaceDetectorsKeepCircles) {
  const cv::Mat textured = Textured();
  ASSERT_FALSE(textured.empty());
  for (const Feature& f : DetectFeatures(textured, "HL+HEL").features) {
    EXPECT_NEAR(Anisotropy(f.shape), 1.0, 1e-3);
  }
  int elongated = 0;
  const FeatureSet affine = DetectFeatures(textured, "HA+HE");
  for (const Feature& f : affine.features) elongated += Anisotropy(f.shape) > 1.2;
  EXPECT_GT(elongated, static_cast<int>(affine.size()) / 4);
}

TEST(DetectFeaturesCombinationTest, ACombinationIsTheUnionOfItsDetectors) {
  const cv::Mat textured = Textured();
  ASSERT_FALSE(textured.empty());
  const FeatureSet mser = DetectFeatures(textured, "M");
  const FeatureSet harris = DetectFeatures(textured, "HA");
  const FeatureSet hessian = DetectFeatures(textured, "HE");
  const FeatureSet all = DetectFeatures(textured, "M+HA+HE");
  EXPECT_EQ(all.size(), mser.size() + harris.size() + hessian.size());
  EXPECT_EQ(all.descriptors.rows, static_cast<int>(all.size()));
  const FeatureSet all_mser = all.OfDetector(DetectorKind::kMser);
  ASSERT_EQ(all_mser.size(), mser.size());
  EXPECT_EQ(cv::norm(all_mser.descriptors, mser.descriptors, cv::NORM_INF), 0);
}

TEST(DetectFeaturesCombinationTest, MaximumKeepsTheStrongestPerDetector) {
  const cv::Mat textured = Textured();
  ASSERT_FALSE(textured.empty());
  FeatureOptions capped;
  capped.max_features_per_detector = 5;
  const FeatureSet all = DetectFeatures(textured, "HE");
  const FeatureSet few = DetectFeatures(textured, "D+M+HE", capped);
  for (DetectorKind kind : {DetectorKind::kDoG, DetectorKind::kMser, DetectorKind::kHessianAffine}) {
    EXPECT_EQ(few.OfDetector(kind).size(), 5u) << DetectorName(kind);
  }
  std::vector<float> responses;
  for (const Feature& f : all.features) responses.push_back(std::abs(f.response));
  std::sort(responses.rbegin(), responses.rend());
  ASSERT_GE(responses.size(), 5u);
  for (const Feature& f : few.OfDetector(DetectorKind::kHessianAffine).features) {
    EXPECT_GE(std::abs(f.response), responses[4]);
  }
}

TEST(DetectFeaturesCombinationTest, ParsesTheThesisLabelsAndLongNames) {
  using K = DetectorKind;
  EXPECT_EQ(ParseDetectorCombination("M+HA+HE"),
            (std::vector<K>{K::kMser, K::kHarrisAffine, K::kHessianAffine}));
  EXPECT_EQ(ParseDetectorCombination("m+ha+he+S"),
            (std::vector<K>{K::kMser, K::kHarrisAffine, K::kHessianAffine}));
  EXPECT_EQ(ParseDetectorCombination("DoG+Hessian-Laplace+HarrisLaplace+HA+HA"),
            (std::vector<K>{K::kDoG, K::kHessianLaplace, K::kHarrisLaplace, K::kHarrisAffine}));
  EXPECT_EQ(FormatDetectorCombination({K::kMser, K::kHarrisAffine, K::kHessianAffine}), "M+HA+HE");
  EXPECT_EQ(FormatDetectorCombination(ParseDetectorCombination("D+HL+HEL")), "D+HL+HEL");
}

TEST(DetectFeaturesCombinationTest, RejectsUnknownLabelsAndGloh) {
  EXPECT_THROW(ParseDetectorCombination("M+XY"), std::invalid_argument);
  EXPECT_THROW(ParseDetectorCombination("M++HE"), std::invalid_argument);
  EXPECT_THROW(ParseDetectorCombination(""), std::invalid_argument);
  EXPECT_THROW(ParseDetectorCombination("S"), std::invalid_argument);
  EXPECT_THROW(ParseDetectorCombination("S+M"), std::invalid_argument);
  EXPECT_THAT(test_support::ErrorOf<std::invalid_argument>([&] { ParseDetectorCombination("M+HA+G"); }),
              ::testing::HasSubstr("GLOH"));
}

TEST(DetectFeaturesInputTest, InvalidImagesRaiseInvalidImageError) {
  EXPECT_THROW(DetectFeatures(cv::Mat(), "M+HA+HE"), InvalidImageError);
  EXPECT_THROW(DetectFeatures(cv::Mat(64, 64, CV_32FC1, cv::Scalar(0.5)), "HE"), InvalidImageError);
  EXPECT_THROW(DetectFeatures(cv::Mat(64, 64, CV_16UC1, cv::Scalar(5)), "D"), InvalidImageError);
  EXPECT_THROW(DetectFeatures(cv::Mat(10, 10, CV_8UC1, cv::Scalar(5)), "M"), InvalidImageError);
}

TEST(DetectFeaturesInputTest, TheSmallestAcceptedImageWorksForEveryDetector) {
  cv::Mat tiny(kMinImageSide, kMinImageSide, CV_8UC1);
  cv::randu(tiny, 0, 255);
  const FeatureSet set = DetectFeatures(tiny, "D+M+HA+HE+HL+HEL");
  EXPECT_EQ(set.descriptors.rows, static_cast<int>(set.size()));
}

TEST(DetectFeaturesInputTest, ColourImagesGiveTheSameFeaturesAsTheirGreyVersion) {
  const cv::Mat gray = Textured();
  ASSERT_FALSE(gray.empty());
  cv::Mat bgr;
  cv::merge(std::vector<cv::Mat>{gray, gray, gray}, bgr);
  EXPECT_EQ(DetectFeatures(bgr, "HE").size(), DetectFeatures(gray, "HE").size());
}

TEST(DetectFeaturesInputTest, InvalidOptionsAreNamed) {
  FeatureOptions options;
  options.descriptor.clip_threshold = 0;
  EXPECT_THAT(test_support::ErrorOf<std::invalid_argument>([&] {
                DetectFeatures(test_support::FlatImage({32, 32}), "HE", options);
              }),
              ::testing::HasSubstr("clip_threshold"));
}

}  // namespace
}  // namespace robotd::perception
