#include <gtest/gtest.h>

#include <stdexcept>

#include "perception/vocabulary_tree/descriptor_encoding.h"

namespace robotd::perception {
namespace {

TEST(DescriptorEncoding, ScalesBy512RoundsAndSaturates) {
  cv::Mat unit(2, 128, CV_32F, cv::Scalar(0));
  unit.at<float>(0, 0) = 0.1f;      // 51.2 -> 51
  unit.at<float>(0, 1) = 0.2f;      // 102.4 -> 102
  unit.at<float>(0, 2) = 0.6f;      // 307 -> 255
  unit.at<float>(1, 127) = 0.001f;  // 0.512 -> 1
  const cv::Mat bytes = SiftDescriptorsToBytes(unit);
  ASSERT_EQ(bytes.type(), CV_8U);
  EXPECT_EQ(bytes.at<uint8_t>(0, 0), 51);
  EXPECT_EQ(bytes.at<uint8_t>(0, 1), 102);
  EXPECT_EQ(bytes.at<uint8_t>(0, 2), 255);
  EXPECT_EQ(bytes.at<uint8_t>(0, 3), 0);
  EXPECT_EQ(bytes.at<uint8_t>(1, 127), 1);
  EXPECT_EQ(SiftDescriptorsToBytes(bytes).data, bytes.data);  // bytes pass through
  EXPECT_EQ(SiftDescriptorsToBytes(cv::Mat()).cols, 128);
  EXPECT_THROW(SiftDescriptorsToBytes(cv::Mat(1, 64, CV_32F)), std::invalid_argument);
}

}  // namespace
}  // namespace robotd::perception
