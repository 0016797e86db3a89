#include <gtest/gtest.h>

#include "perception/features/image_input.h"

namespace robotd::perception {
namespace {

TEST(ImageInputTest, GreyImagePassesThroughWithoutCopy) {
  const cv::Mat gray(32, 40, CV_8UC1, cv::Scalar(7));
  const cv::Mat out = ToGray8(gray, "test");
  EXPECT_EQ(out.data, gray.data);
}

TEST(ImageInputTest, ColourImagesBecomeGrey) {
  const cv::Mat bgr(32, 40, CV_8UC3, cv::Scalar(10, 20, 30));
  const cv::Mat out = ToGray8(bgr, "test");
  EXPECT_EQ(out.type(), CV_8UC1);
  EXPECT_EQ(out.size(), bgr.size());
  EXPECT_NEAR(out.at<uint8_t>(0, 0), 0.114 * 10 + 0.587 * 20 + 0.299 * 30, 1);
  EXPECT_EQ(ToGray8(cv::Mat(32, 40, CV_8UC4, cv::Scalar(1, 2, 3, 4)), "test").type(), CV_8UC1);
}

void ExpectRejected(const cv::Mat& image, const std::string& fragment) {
  try {
    ToGray8(image, "DetectFeatures");
    FAIL() << "expected InvalidImageError containing '" << fragment << "'";
  } catch (const InvalidImageError& error) {
    const std::string message = error.what();
    EXPECT_NE(message.find("DetectFeatures"), std::string::npos) << message;
    EXPECT_NE(message.find(fragment), std::string::npos) << message;
  }
}

TEST(ImageInputTest, BadImagesAreRejectedWithANamedReason) {
  ExpectRejected(cv::Mat(), "empty");
  ExpectRejected(cv::Mat(32, 32, CV_32FC1, cv::Scalar(0)), "8-bit");
  ExpectRejected(cv::Mat(32, 32, CV_16UC1, cv::Scalar(0)), "8-bit");
  ExpectRejected(cv::Mat(32, 32, CV_8UC2, cv::Scalar(0)), "channels");
  ExpectRejected(cv::Mat(8, 64, CV_8UC1, cv::Scalar(0)), "at least 16x16");
  ExpectRejected(cv::Mat(64, 15, CV_8UC1, cv::Scalar(0)), "at least 16x16");
}

}  // namespace
}  // namespace robotd::perception
