#pragma once
// Helpers shared by the tests of drivers/sim: small marker textures and posters (the clock that
// only moves when someone sleeps is tests/support/stepping_clock.h).
#include <atomic>
#include <memory>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "core/clock.h"
#include "drivers/sim/world.h"

namespace robotd::drivers::sim::fakes {

// A dark texture with a bright square of `marker_px` in its centre (power-of-two sides).
inline Texture MarkerTexture(const std::string& name, int size_px = 64, int marker_px = 8) {
  cv::Mat image(size_px, size_px, CV_8UC3, cv::Scalar(20, 20, 20));
  const int start = (size_px - marker_px) / 2;
  image(cv::Rect(start, start, marker_px, marker_px)).setTo(cv::Scalar(255, 255, 255));
  return MakeTexture(name, "test marker", image);
}

// Centroid of the pixels brighter than `threshold` (grey); (-1, -1) when none.
inline cv::Point2d BrightCentroid(const cv::Mat& bgr, int threshold = 128) {
  cv::Mat grey, mask;
  cv::cvtColor(bgr, grey, cv::COLOR_BGR2GRAY);
  cv::threshold(grey, mask, threshold, 255, cv::THRESH_BINARY);
  const cv::Moments m = cv::moments(mask, true);
  if (m.m00 == 0) return {-1, -1};
  return {m.m10 / m.m00, m.m01 / m.m00};
}

// Adds a one-sided poster panel facing the viewer who stands on its right side.
inline void AddPoster(World& world, int texture, cv::Point2d from, cv::Point2d to, double bottom_m, double top_m) {
  Panel panel;
  panel.from = from;
  panel.to = to;
  panel.bottom_m = bottom_m;
  panel.top_m = top_m;
  panel.look = {texture, false, 1, 1, 1};
  panel.back = PanelBack::kPlain;
  panel.obstacle = false;
  panel.owner = "test poster";
  world.panels.push_back(panel);
}

}  // namespace robotd::drivers::sim::fakes
