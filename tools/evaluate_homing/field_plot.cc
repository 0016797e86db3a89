#include "tools/evaluate_homing/field_plot.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>

namespace robotd::tools {

cv::Mat DrawHomeVectorField(const FieldPlotInput& input) {
  // The extent: the plan's panels, or the grid with a border.
  double min_x = std::numeric_limits<double>::infinity(), min_y = min_x, max_x = -min_x, max_y = -min_x;
  auto extend = [&](cv::Point2d p) {
    min_x = std::min(min_x, p.x), max_x = std::max(max_x, p.x);
    min_y = std::min(min_y, p.y), max_y = std::max(max_y, p.y);
  };
  for (const cv::Point2d& p : input.positions_m) extend(p);
  if (input.world != nullptr) {
    for (const drivers::sim::Panel& panel : input.world->panels) {
      if (!panel.obstacle) continue;
      extend(panel.from), extend(panel.to);
    }
  }
  const double border_m = 0.4;
  min_x -= border_m, min_y -= border_m, max_x += border_m, max_y += border_m;
  const double span = std::max(max_x - min_x, max_y - min_y);
  const double scale = std::clamp(1400.0 / span, 20.0, 160.0);  // pixels per metre
  const int title_px = 40;
  const cv::Size size(static_cast<int>((max_x - min_x) * scale),
                      static_cast<int>((max_y - min_y) * scale) + title_px);
  cv::Mat image(size, CV_8UC3, cv::Scalar(255, 255, 255));
  // y north is up.
  auto pixel = [&](cv::Point2d p) {
    return cv::Point(static_cast<int>(std::lround((p.x - min_x) * scale)),
                     static_cast<int>(std::lround((max_y - p.y) * scale)) + title_px);
  };

  if (input.world != nullptr) {
    for (const drivers::sim::Slab& slab : input.world->slabs) {
      const cv::Point2d along(std::cos(slab.yaw_rad), std::sin(slab.yaw_rad)), across(-along.y, along.x);
      std::vector<cv::Point> corners;
      for (auto [a, b] : {std::pair{1, 1}, {1, -1}, {-1, -1}, {-1, 1}}) {
        corners.push_back(
            pixel(slab.center + a * slab.half_length_m * along + b * slab.half_width_m * across));
      }
      cv::fillConvexPoly(image, corners, cv::Scalar(225, 225, 225), cv::LINE_AA);
      cv::polylines(image, corners, true, cv::Scalar(160, 160, 160), 1, cv::LINE_AA);
    }
    for (const drivers::sim::Panel& panel : input.world->panels) {
      const bool wall = panel.obstacle;
      cv::line(image, pixel(panel.from), pixel(panel.to),
               wall ? cv::Scalar(40, 40, 40) : cv::Scalar(0, 140, 220), wall ? 3 : 2, cv::LINE_AA);
    }
  }

  // The spacing of the grid sets the length of the arrows.
  double spacing = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < input.positions_m.size(); ++i) {
    for (size_t j = i + 1; j < input.positions_m.size(); ++j) {
      spacing = std::min(spacing, cv::norm(input.positions_m[i] - input.positions_m[j]));
    }
  }
  if (!std::isfinite(spacing)) spacing = 0.5;
  const double arrow_m = 0.7 * spacing;
  const int radius = std::max(3, static_cast<int>(0.12 * spacing * scale));
  for (const navigation::GridHomeVector& vector : input.vectors) {
    if (vector.home != input.home) continue;
    const cv::Point2d from = input.positions_m[vector.current];
    const cv::Point2d to =
        from + arrow_m * cv::Point2d(std::cos(vector.estimated_rad), std::sin(vector.estimated_rad));
    const cv::Point2d truth =
        from + arrow_m * cv::Point2d(std::cos(vector.true_rad), std::sin(vector.true_rad));
    cv::line(image, pixel(from), pixel(truth), cv::Scalar(190, 230, 190), 1,
             cv::LINE_AA);  // geometric direction
    // Colour from green (0 degrees error) to red (180).
    const double t = vector.error_rad / M_PI;
    cv::arrowedLine(image, pixel(from), pixel(to), cv::Scalar(0, 200 * (1 - t), 255 * t), 2, cv::LINE_AA, 0,
                    0.25);
  }
  for (size_t i = 0; i < input.positions_m.size(); ++i) {
    const bool home = static_cast<int>(i) == input.home;
    cv::circle(image, pixel(input.positions_m[i]), radius,
               home ? cv::Scalar(0, 0, 230) : cv::Scalar(90, 60, 20), home ? cv::FILLED : 1, cv::LINE_AA);
  }
  cv::putText(image, input.title, {8, 26}, cv::FONT_HERSHEY_SIMPLEX, 0.6, cv::Scalar(0, 0, 0), 1,
              cv::LINE_AA);
  // A 1 m scale bar.
  const cv::Point bar(size.width - static_cast<int>(scale) - 12, size.height - 12);
  cv::line(image, bar, bar + cv::Point(static_cast<int>(scale), 0), cv::Scalar(0, 0, 0), 2);
  cv::putText(image, "1 m", bar + cv::Point(0, -6), cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(0, 0, 0), 1,
              cv::LINE_AA);
  return image;
}

}  // namespace robotd::tools
