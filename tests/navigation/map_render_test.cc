// The map picture: nodes where their pose hints say, thumbnails drawn, edges between nodes.
#include "navigation/map_render.h"

#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/atomic_file.h"
#include "support/temp_dir.h"

namespace robotd::navigation {
namespace map_render_test {

std::string GreenThumbnail() {
  std::vector<uchar> png;
  cv::imencode(".png", cv::Mat(40, 200, CV_8UC3, cv::Scalar(0, 255, 0)), png);
  return std::string(png.begin(), png.end());
}

TEST(MapRender, DrawsNodesEdgesAndThumbnails) {
  TopologicalMap map;
  MapNode a, b;
  a.name = "west";
  a.pose_hint = {0, 0, 0};
  a.thumbnail = GreenThumbnail();
  b.name = "east";
  b.pose_hint = {10, 0, 0};
  map.AddNode(a);
  map.AddNode(b);
  map.Link("west", "east", 10.0);
  MapRenderOptions options;
  const cv::Mat image = RenderMap(map, options);
  ASSERT_EQ(image.size(), cv::Size(options.width_px, options.height_px));
  // Green thumbnail pixels exist (one node has a thumbnail), and they sit in the left half.
  cv::Mat green;
  cv::inRange(image, cv::Scalar(0, 200, 0), cv::Scalar(60, 255, 60), green);
  ASSERT_GT(cv::countNonZero(green), 1000);
  const cv::Moments m = cv::moments(green, true);
  EXPECT_LT(m.m10 / m.m00, options.width_px / 2);
  // The edge colour appears between the nodes.
  cv::Mat edge;
  cv::inRange(image, cv::Scalar(50, 110, 30), cv::Scalar(70, 130, 50), edge);
  EXPECT_GT(cv::countNonZero(edge), 500);
  test_support::TempDir dir;
  WriteMapPng(map, dir / "map.png", options);
  EXPECT_EQ(cv::imread((dir / "map.png").string()).size(), image.size());
}

TEST(MapRender, AnEmptyMapStillRenders) {
  EXPECT_FALSE(RenderMap(TopologicalMap()).empty());
  MapRenderOptions options;
  options.thumbnail_width_px = -1;
  EXPECT_THROW(RenderMap(TopologicalMap(), options), std::invalid_argument);
}

}  // namespace map_render_test
}  // namespace robotd::navigation
