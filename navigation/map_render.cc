#include "navigation/map_render.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "core/atomic_file.h"
#include "navigation/map_path.h"

namespace robotd::navigation {

void MapRenderOptions::Check() const {
  if (width_px < 100 || height_px < 100 || width_px > 16384 || height_px > 16384) {
    throw std::invalid_argument("MapRenderOptions.width_px/height_px: must be in [100, 16384]");
  }
  if (thumbnail_width_px < 0 || thumbnail_width_px > width_px) {
    throw std::invalid_argument("MapRenderOptions.thumbnail_width_px: must be in [0, width_px], got " +
                                std::to_string(thumbnail_width_px));
  }
  if (margin_px < 0 || 2 * margin_px >= std::min(width_px, height_px)) {
    throw std::invalid_argument("MapRenderOptions.margin_px: must leave room for the map, got " +
                                std::to_string(margin_px));
  }
}

cv::Mat RenderMap(const TopologicalMap& map, const MapRenderOptions& options) {
  options.Check();
  cv::Mat canvas(options.height_px, options.width_px, CV_8UC3, cv::Scalar(250, 250, 250));
  const std::vector<MapNode>& nodes = map.nodes();
  if (nodes.empty()) {
    cv::putText(canvas, "empty map", {options.margin_px, options.height_px / 2}, cv::FONT_HERSHEY_SIMPLEX,
                1.0, cv::Scalar(80, 80, 80), 2, cv::LINE_AA);
    return canvas;
  }
  // World (x east, y north) to canvas, same scale on both axes; room below each dot for a thumbnail.
  double min_x = 1e18, max_x = -1e18, min_y = 1e18, max_y = -1e18;
  for (const MapNode& node : nodes) {
    min_x = std::min(min_x, node.pose_hint.x_m), max_x = std::max(max_x, node.pose_hint.x_m);
    min_y = std::min(min_y, node.pose_hint.y_m), max_y = std::max(max_y, node.pose_hint.y_m);
  }
  const int thumb_w = options.thumbnail_width_px;
  const int usable_w = options.width_px - 2 * options.margin_px - thumb_w;
  const int usable_h = options.height_px - 2 * options.margin_px - thumb_w / 4 - 30;
  const double span = std::max({max_x - min_x, max_y - min_y, 1e-6});
  const double scale = std::min(std::max(usable_w, 1) / span, std::max(usable_h, 1) / span);
  auto to_canvas = [&](const drivers::Pose2D& pose) {
    return cv::Point(
        static_cast<int>(std::lround(options.margin_px + thumb_w / 2 + (pose.x_m - min_x) * scale)),
        static_cast<int>(std::lround(options.margin_px + 20 + (max_y - pose.y_m) * scale)));
  };
  for (const MapEdge& edge : map.edges()) {
    const MapNode* a = map.Find(edge.from);
    const MapNode* b = map.Find(edge.to);
    if (a == nullptr || b == nullptr) continue;
    const cv::Point pa = to_canvas(a->pose_hint), pb = to_canvas(b->pose_hint);
    const cv::Scalar colour = edge.traversable ? cv::Scalar(60, 120, 40) : cv::Scalar(170, 170, 170);
    cv::line(canvas, pa, pb, colour, edge.traversable ? 3 : 1, cv::LINE_AA);
    char label[32];
    std::snprintf(label, sizeof(label), "%.1f m%s", EdgeLength(map, edge), edge.length_m ? "" : "?");
    cv::putText(canvas, label, (pa + pb) / 2 + cv::Point(4, -4), cv::FONT_HERSHEY_SIMPLEX, 0.45, colour, 1,
                cv::LINE_AA);
  }
  for (const MapNode& node : nodes) {
    const cv::Point at = to_canvas(node.pose_hint);
    if (thumb_w > 0 && !node.thumbnail.empty()) {
      const std::vector<uchar> bytes(node.thumbnail.begin(), node.thumbnail.end());
      cv::Mat thumbnail = cv::imdecode(bytes, cv::IMREAD_COLOR);
      if (!thumbnail.empty()) {
        cv::resize(thumbnail, thumbnail,
                   cv::Size(thumb_w, std::max(1, thumbnail.rows * thumb_w / std::max(thumbnail.cols, 1))), 0,
                   0, cv::INTER_AREA);
        const cv::Rect place = cv::Rect(at.x - thumb_w / 2, at.y + 12, thumbnail.cols, thumbnail.rows) &
                               cv::Rect({}, canvas.size());
        if (place.area() > 0) {
          thumbnail(
              cv::Rect(place.x - (at.x - thumb_w / 2), place.y - (at.y + 12), place.width, place.height))
              .copyTo(canvas(place));
          cv::rectangle(canvas, place, cv::Scalar(90, 90, 90), 1);
        }
      }
    }
    cv::circle(canvas, at, 8, cv::Scalar(30, 60, 200), cv::FILLED, cv::LINE_AA);
    // Heading at capture: where the panorama's pan 0 looked.
    const cv::Point heading(static_cast<int>(std::lround(18 * std::cos(node.heading_rad))),
                            static_cast<int>(std::lround(-18 * std::sin(node.heading_rad))));
    cv::line(canvas, at, at + heading, cv::Scalar(30, 60, 200), 2, cv::LINE_AA);
    cv::putText(canvas, node.name, at + cv::Point(12, -8), cv::FONT_HERSHEY_SIMPLEX, 0.6,
                cv::Scalar(20, 20, 20), 2, cv::LINE_AA);
  }
  return canvas;
}

void WriteMapPng(const TopologicalMap& map, const std::filesystem::path& path,
                 const MapRenderOptions& options) {
  std::vector<uchar> png;
  if (!cv::imencode(".png", RenderMap(map, options), png))
    throw FileError(path.string() + ": PNG encoding failed");
  WriteFileAtomically(path, std::string_view(reinterpret_cast<const char*>(png.data()), png.size()));
}

}  // namespace robotd::navigation
