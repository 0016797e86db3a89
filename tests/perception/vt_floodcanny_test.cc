#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "perception/vocabulary_tree/floodcanny.h"

namespace robotd::perception {
namespace {

// Two flat rectangles on a flat background, plus a speck too small to be a region.
cv::Mat Scene() {
  cv::Mat image(240, 320, CV_8UC1, cv::Scalar(60));
  cv::rectangle(image, cv::Rect(20, 30, 100, 80), cv::Scalar(200), cv::FILLED);
  cv::rectangle(image, cv::Rect(180, 120, 60, 60), cv::Scalar(130), cv::FILLED);
  cv::rectangle(image, cv::Rect(280, 20, 10, 10), cv::Scalar(250), cv::FILLED);
  return image;
}

TEST(FloodCanny, EdgesBoundRegionsAndSmallOnesAreDropped) {
  const FloodCannySegmentation segmentation = SegmentFloodCanny(Scene(), {});
  // Background, big rectangle, small rectangle; the 10 x 10 speck is under 900 px.
  ASSERT_EQ(segmentation.regions.size(), 3u);
  int matched = 0;
  for (const FloodCannyRegion& region : segmentation.regions) {
    const cv::Point centre(cvRound(region.centroid.x), cvRound(region.centroid.y));
    if (cv::Rect(20, 30, 100, 80).contains(centre) && region.area_px < 8000) {
      EXPECT_GT(region.area_px, 6500);  // the inside, less the dilated edge band
      EXPECT_TRUE((cv::Rect(18, 28, 104, 84) & region.bounding_box) == region.bounding_box);
      ++matched;
    }
    if (cv::Rect(180, 120, 60, 60).contains(centre) && region.area_px < 3600) ++matched;
  }
  EXPECT_EQ(matched, 2);
  EXPECT_EQ(segmentation.labels.type(), CV_32S);
  EXPECT_EQ(segmentation.labels.at<int>(30, 20), 0);  // corner of the rectangle lies on an edge
}

TEST(FloodCanny, FiveWindowsPerRegionCentredAndClipped) {
  const cv::Mat image = Scene();
  FloodCannyOptions options;
  options.max_region_area_fraction = 0.5;  // drop the background region
  const FloodCannySegmentation segmentation = SegmentFloodCanny(image, options);
  ASSERT_EQ(segmentation.regions.size(), 2u);
  const auto windows = FloodCannyWindows(segmentation, image.size(), options);
  ASSERT_EQ(windows.size(), 10u);
  int unclipped = 0;
  for (size_t r = 0; r < 2; ++r) {
    const FloodCannyRegion& region = segmentation.regions[r];
    for (size_t w = 0; w < 5; ++w) {
      const cv::Rect& window = windows[r * 5 + w];
      EXPECT_TRUE((window & cv::Rect(0, 0, 320, 240)) == window);
      if (window.x == 0 || window.y == 0 || window.br().x == 320 || window.br().y == 240)
        continue;  // clipped
      EXPECT_NEAR(window.x + window.width / 2.0, region.centroid.x, 1.5);
      EXPECT_NEAR(window.width, region.bounding_box.width * options.window_scales[w], 1.0);
      ++unclipped;
    }
  }
  EXPECT_GE(unclipped, 6);
}

TEST(FloodCanny, LeavesInputPixelsUntouched) {
  const cv::Mat image = Scene();
  const cv::Mat copy = image.clone();
  SegmentFloodCanny(image, {});
  EXPECT_EQ(cv::norm(image, copy, cv::NORM_INF), 0.0);
}

TEST(FloodCanny, AcceptsColourAndRejectsOtherImages) {
  cv::Mat colour;
  cv::cvtColor(Scene(), colour, cv::COLOR_GRAY2BGR);
  EXPECT_EQ(SegmentFloodCanny(colour, {}).regions.size(), 3u);
  EXPECT_THROW(SegmentFloodCanny(cv::Mat(), {}), std::invalid_argument);
  EXPECT_THROW(SegmentFloodCanny(cv::Mat(10, 10, CV_32F, cv::Scalar(0)), {}), std::invalid_argument);
}

}  // namespace
}  // namespace robotd::perception
