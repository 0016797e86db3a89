#include "daemon/goto_picture.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/atomic_file.h"
#include "drivers/sim/simulation.h"

namespace robotd {

void WriteGotoPicture(const std::filesystem::path& path, const navigation::TopologicalMap& map,
                      const drivers::sim::Simulation* simulation, const std::vector<drivers::Pose2D>& true_path,
                      const std::vector<drivers::Pose2D>& odometry_path, const std::vector<std::string>& planned) {
  // Extent: the world's obstacles when simulated, else the nodes and both paths.
  double min_x = 1e18, max_x = -1e18, min_y = 1e18, max_y = -1e18;
  auto grow = [&](double x, double y) {
    min_x = std::min(min_x, x), max_x = std::max(max_x, x);
    min_y = std::min(min_y, y), max_y = std::max(max_y, y);
  };
  if (simulation) {
    for (const auto& panel : simulation->world().panels) {
      grow(panel.from.x, panel.from.y);
      grow(panel.to.x, panel.to.y);
    }
  }
  for (const auto& node : map.nodes()) grow(node.pose_hint.x_m, node.pose_hint.y_m);
  for (const auto& pose : true_path) grow(pose.x_m, pose.y_m);
  for (const auto& pose : odometry_path) grow(pose.x_m, pose.y_m);
  if (min_x > max_x) grow(0, 0);
  const int margin = 30, max_side = 1400;
  const double span = std::max({max_x - min_x, max_y - min_y, 1.0});
  const double scale = (max_side - 2 * margin) / span;
  const int width = static_cast<int>(std::ceil((max_x - min_x) * scale)) + 2 * margin;
  const int height = static_cast<int>(std::ceil((max_y - min_y) * scale)) + 2 * margin + 40;
  cv::Mat canvas(height, width, CV_8UC3, cv::Scalar(252, 252, 252));
  auto at = [&](double x, double y) {
    return cv::Point(static_cast<int>(std::lround(margin + (x - min_x) * scale)),
                     static_cast<int>(std::lround(margin + (max_y - y) * scale)));
  };
  if (simulation) {
    for (const auto& panel : simulation->world().panels) {
      const cv::Scalar colour = panel.obstacle ? cv::Scalar(70, 70, 70) : cv::Scalar(150, 200, 225);
      cv::line(canvas, at(panel.from.x, panel.from.y), at(panel.to.x, panel.to.y), colour, panel.obstacle ? 2 : 3,
               cv::LINE_AA);
    }
  }
  auto on_plan = [&](const std::string& a, const std::string& b) {
    for (size_t i = 0; i + 1 < planned.size(); ++i) {
      if ((planned[i] == a && planned[i + 1] == b) || (planned[i] == b && planned[i + 1] == a)) return true;
    }
    return false;
  };
  for (const auto& edge : map.edges()) {
    const auto* a = map.Find(edge.from);
    const auto* b = map.Find(edge.to);
    if (!a || !b) continue;
    const bool used = on_plan(edge.from, edge.to);
    cv::line(canvas, at(a->pose_hint.x_m, a->pose_hint.y_m), at(b->pose_hint.x_m, b->pose_hint.y_m),
             used ? cv::Scalar(40, 165, 250) : cv::Scalar(215, 215, 215), used ? 6 : 2, cv::LINE_AA);
  }
  auto polyline = [&](const std::vector<drivers::Pose2D>& poses, const cv::Scalar& colour) {
    std::vector<cv::Point> points;
    for (const auto& pose : poses) points.push_back(at(pose.x_m, pose.y_m));
    if (points.size() >= 2) cv::polylines(canvas, points, false, colour, 2, cv::LINE_AA);
    if (!points.empty()) cv::circle(canvas, points.front(), 5, colour, cv::FILLED, cv::LINE_AA);
  };
  polyline(odometry_path, cv::Scalar(40, 40, 220));
  polyline(true_path, cv::Scalar(40, 160, 40));
  for (const auto& node : map.nodes()) {
    const cv::Point p = at(node.pose_hint.x_m, node.pose_hint.y_m);
    const bool goal = !planned.empty() && node.name == planned.back();
    cv::circle(canvas, p, goal ? 8 : 5, goal ? cv::Scalar(0, 120, 230) : cv::Scalar(60, 60, 180), cv::FILLED,
               cv::LINE_AA);
    cv::putText(canvas, node.name, p + cv::Point(7, -6), cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(30, 30, 30), 1,
                cv::LINE_AA);
  }
  cv::putText(canvas, "green: true path   red: odometry   orange: planned edges   grey: map edges   dark: walls   tan: posters",
              {margin, height - 15}, cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(60, 60, 60), 1, cv::LINE_AA);
  std::vector<uchar> png;
  cv::imencode(".png", canvas, png);
  if (!path.parent_path().empty()) std::filesystem::create_directories(path.parent_path());
  WriteFileAtomically(path, std::string(png.begin(), png.end()));
}

}  // namespace robotd
