#include <gtest/gtest.h>

#include "perception/features/detect_features.h"
#include "perception/matching/descriptor_matching.h"
#include "perception/support/features_test_images.h"

namespace robotd::perception {
namespace {

cv::Mat Rows(std::initializer_list<std::initializer_list<float>> rows) {
  cv::Mat m(0, static_cast<int>(rows.begin()->size()), CV_32F);
  for (const auto& row : rows) m.push_back(cv::Mat(std::vector<float>(row)).t());
  return m;
}

TEST(DescriptorMatchingTest, RatioTestRejectsAmbiguousMatches) {
  const cv::Mat train = Rows({{0, 0}, {10, 0}, {10.2f, 0}});
  const cv::Mat query = Rows({{0.5f, 0}, {10.1f, 0}});
  MatchOptions options;
  options.mutual = false;
  const auto matches = MatchDescriptors(query, train, options);
  ASSERT_EQ(matches.size(), 1u);  // the second query is equally close to train rows 1 and 2
  EXPECT_EQ(matches[0].query, 0);
  EXPECT_EQ(matches[0].train, 0);
  EXPECT_NEAR(matches[0].distance, 0.5, 1e-5);
  EXPECT_NEAR(matches[0].ratio, 0.5 / 9.5, 1e-5);
  options.max_distance_ratio = 1;
  EXPECT_EQ(MatchDescriptors(query, train, options).size(), 2u);
}

TEST(DescriptorMatchingTest, MutualMatchingDropsManyToOneMatches) {
  const cv::Mat train = Rows({{0, 0}, {100, 0}});
  const cv::Mat query = Rows({{1, 0}, {3, 0}, {99, 0}});
  MatchOptions options;
  options.mutual = false;
  EXPECT_EQ(MatchDescriptors(query, train, options).size(), 3u);
  options.mutual = true;
  const auto mutual = MatchDescriptors(query, train, options);
  ASSERT_EQ(mutual.size(), 2u);
  EXPECT_EQ(mutual[0].query, 0);  // query 1 chose train 0 too but train 0 prefers query 0
  EXPECT_EQ(mutual[1].query, 2);
  EXPECT_EQ(mutual[1].train, 1);
}

TEST(DescriptorMatchingTest, ASingleTrainRowCannotFailTheRatioTest) {
  const auto matches = MatchDescriptors(Rows({{1, 2}}), Rows({{1, 3}}));
  ASSERT_EQ(matches.size(), 1u);
  EXPECT_FLOAT_EQ(matches[0].ratio, 0);
}

TEST(DescriptorMatchingTest, BadInputIsRejected) {
  EXPECT_THROW(MatchDescriptors(Rows({{1, 2}}), Rows({{1, 2, 3}})), InvalidDescriptorsError);
  EXPECT_THROW(MatchDescriptors(cv::Mat(2, 2, CV_8U, cv::Scalar(1)), Rows({{1, 2}})),
               InvalidDescriptorsError);
  MatchOptions options;
  options.max_distance_ratio = 0;
  EXPECT_THROW(MatchDescriptors(Rows({{1, 2}}), Rows({{1, 2}}), options), std::invalid_argument);
  EXPECT_TRUE(MatchDescriptors(cv::Mat(0, 2, CV_32F), Rows({{1, 2}})).empty());
}

// Detects on a real photo and on a synthetic warp of it; the matches must agree with the warp.
class WarpedPhotoMatchingTest : public ::testing::TestWithParam<std::tuple<const char*, NeighborSearchKind>> {
};

TEST_P(WarpedPhotoMatchingTest, RecoversTheKnownCorrespondences) {
  const auto [combination, search] = GetParam();
  const cv::Mat photo = test_support::PhotoCrop("graf1.png", {240, 200});
  ASSERT_FALSE(photo.empty()) << "opencv-doc photos missing in " << ROBOTD_OPENCV_DATA_DIR;
  const cv::Matx33d h = test_support::TestHomography(photo.size(), 0.35, 0.9, 2e-4);
  const cv::Mat warped = test_support::Warp(photo, h);
  const FeatureSet a = DetectFeatures(photo, combination);
  const FeatureSet b = DetectFeatures(warped, combination);
  MatchOptions options;
  options.search.kind = search;
  options.search.checks = 128;
  const auto matches = MatchDescriptors(a.descriptors, b.descriptors, options);
  int correct = 0;
  for (const FeatureMatch& m : matches) {
    const cv::Point2f p = a.features[m.query].position;
    const cv::Vec3d projected = h * cv::Vec3d(p.x, p.y, 1);
    const cv::Point2f expected(static_cast<float>(projected[0] / projected[2]),
                               static_cast<float>(projected[1] / projected[2]));
    correct += cv::norm(expected - b.features[m.train].position) < 3.0;
  }
  EXPECT_GE(correct, 20) << combination << ": " << matches.size() << " matches";
  EXPECT_GE(correct, 0.8 * static_cast<double>(matches.size())) << combination;
}

INSTANTIATE_TEST_SUITE_P(Detectors, WarpedPhotoMatchingTest,
                         ::testing::Values(std::make_tuple("D", NeighborSearchKind::kExact),
                                           std::make_tuple("HE", NeighborSearchKind::kExact),
                                           std::make_tuple("M+HA", NeighborSearchKind::kExact),
                                           std::make_tuple("HE", NeighborSearchKind::kKdForest)));

}  // namespace
}  // namespace robotd::perception
