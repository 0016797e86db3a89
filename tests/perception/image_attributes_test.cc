#include "perception/features/image_attributes.h"

#include <gtest/gtest.h>

#include "perception/features/image_input.h"
#include "perception/support/features_test_images.h"

namespace robotd::perception {
namespace {

TEST(ImageAttributesTest, FlatImageHasItsValueNoSpreadAndNoEntropy) {
  const ImageAttributes attributes = ComputeImageAttributes(test_support::FlatImage({64, 48}, 90));
  EXPECT_DOUBLE_EQ(attributes.full.mean, 90);
  EXPECT_DOUBLE_EQ(attributes.full.stddev, 0);
  EXPECT_DOUBLE_EQ(attributes.full.entropy_bits, 0);
  EXPECT_DOUBLE_EQ(attributes.reduced.mean, 90);
  EXPECT_EQ(attributes.dog_count, 0);
}

TEST(ImageAttributesTest, HalfBlackHalfWhiteHasOneBitOfEntropy) {
  cv::Mat image(40, 40, CV_8UC1, cv::Scalar(0));
  image.colRange(20, 40).setTo(255);
  ImageAttributeOptions options;
  options.count_dog = false;
  const ImageAttributes attributes = ComputeImageAttributes(image, options);
  EXPECT_DOUBLE_EQ(attributes.full.mean, 127.5);
  EXPECT_DOUBLE_EQ(attributes.full.stddev, 127.5);
  EXPECT_NEAR(attributes.full.entropy_bits, 1.0, 1e-12);
  EXPECT_EQ(attributes.dog_count, -1);
  // The 10x10 area reduction keeps the two halves exactly (40 is a multiple of 10).
  EXPECT_NEAR(attributes.reduced.mean, 127.5, 1e-9);
  EXPECT_NEAR(attributes.reduced.entropy_bits, 1.0, 1e-12);
}

TEST(ImageAttributesTest, UniformNoiseHasNearlyEightBitsAndManyDogPoints) {
  cv::Mat noise(128, 128, CV_8UC1);
  cv::RNG rng(3);
  rng.fill(noise, cv::RNG::UNIFORM, 0, 256);
  const ImageAttributes attributes = ComputeImageAttributes(noise);
  EXPECT_GT(attributes.full.entropy_bits, 7.9);
  EXPECT_LT(attributes.reduced.stddev, attributes.full.stddev / 4);  // averaging removes the noise
  EXPECT_GT(attributes.dog_count, 20);
}

TEST(ImageAttributesTest, StatisticsOfAColourPhotoUseItsGreyLevels) {
  const cv::Mat gray = test_support::PhotoCrop("graf1.png", {120, 90});
  ASSERT_FALSE(gray.empty());
  cv::Mat bgr;
  cv::merge(std::vector<cv::Mat>{gray, gray, gray}, bgr);
  const ImageAttributes attributes = ComputeImageAttributes(bgr);
  cv::Scalar mean, stddev;
  cv::meanStdDev(gray, mean, stddev);
  EXPECT_NEAR(attributes.full.mean, mean[0], 1e-6);
  EXPECT_NEAR(attributes.full.stddev, stddev[0], 1e-6);
  EXPECT_GT(attributes.full.entropy_bits, 4);
  EXPECT_GT(attributes.dog_count, 0);
}

TEST(ImageAttributesTest, InvalidImagesAreRejected) {
  EXPECT_THROW(ComputeImageAttributes(cv::Mat()), InvalidImageError);
  EXPECT_THROW(ComputeImageAttributes(cv::Mat(32, 32, CV_64FC1, cv::Scalar(0))), InvalidImageError);
  EXPECT_THROW(ComputeImageAttributes(cv::Mat(4, 4, CV_8UC1, cv::Scalar(0))), InvalidImageError);
}

}  // namespace
}  // namespace robotd::perception
