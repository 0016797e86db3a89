#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "perception/sift_recognition/blurred_model_views.h"

namespace robotd::perception {
namespace blurred_model_views_test {

TEST(BlurredModelViews, MotionBlurSmearsAlongTheMotionOnly) {
  cv::Mat dot = cv::Mat::zeros(41, 41, CV_8U);
  dot.at<uint8_t>(20, 20) = 255;
  cv::Mat image;
  dot.convertTo(image, CV_32F);
  const cv::Mat blurred = MotionBlur(image, 9, 0);
  EXPECT_NEAR(cv::sum(blurred)[0], 255, 1e-2);  // the kernel is normalized
  EXPECT_GT(blurred.at<float>(20, 24), 0);      // smeared 4 px to the side
  EXPECT_EQ(blurred.at<float>(20, 27), 0);      // but not beyond half the length
  EXPECT_EQ(blurred.at<float>(24, 20), 0);      // and not vertically
  const cv::Mat vertical = MotionBlur(image, 9, CV_PI / 2);
  EXPECT_GT(vertical.at<float>(24, 20), 0);
  EXPECT_EQ(vertical.at<float>(20, 24), 0);
}

TEST(BlurredModelViews, AddsOneViewPerImageAndLength) {
  const cv::Mat image(60, 80, CV_8UC3, cv::Scalar(10, 20, 30));
  BlurredViewOptions options;
  options.lengths_px = {9, 18};
  const std::vector<ModelImage> views =
      WithBlurredViews({ModelImage{image, {}, cv::Rect(5, 5, 40, 30)}}, options);
  ASSERT_EQ(views.size(), 3u);
  EXPECT_EQ(views[2].image.size(), image.size());
  EXPECT_EQ(views[2].box, cv::Rect(5, 5, 40, 30));
  options.lengths_px = {0.5};
  EXPECT_THROW(options.Check(), std::invalid_argument);
}

}  // namespace blurred_model_views_test
}  // namespace robotd::perception
