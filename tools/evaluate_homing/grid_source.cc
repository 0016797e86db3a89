#include "tools/evaluate_homing/grid_source.h"

#include <fmt/format.h>

#include <cmath>
#include <fstream>
#include <limits>
#include <opencv2/imgcodecs.hpp>
#include <stdexcept>
#include <string_view>

#include "core/atomic_file.h"

namespace robotd::tools {

cv::Rect2d DefaultRegion(const drivers::sim::World& world) {
  if (world.name == "robotics laboratory") return {0, 0, 5.25, 11.2};
  if (world.name == "corridor") return {0, 0, 22, 2.2};
  double min_x = std::numeric_limits<double>::infinity(), min_y = min_x, max_x = -min_x, max_y = -min_x;
  for (const drivers::sim::Panel& panel : world.panels) {
    if (!panel.obstacle) continue;
    for (const cv::Point2d& p : {panel.from, panel.to}) {
      min_x = std::min(min_x, p.x), max_x = std::max(max_x, p.x);
      min_y = std::min(min_y, p.y), max_y = std::max(max_y, p.y);
    }
  }
  if (!std::isfinite(min_x)) return {0, 0, 1, 1};
  return {min_x, min_y, max_x - min_x, max_y - min_y};
}

void WorldGridOptions::Check() const {
  auto fail = [](std::string_view field, std::string_view range, double value) {
    throw std::invalid_argument(fmt::format("WorldGridOptions.{}: must be {}, got {}", field, range, value));
  };
  if (!(spacing_m <= 0 || spacing_m >= 0.05)) fail("spacing_m", "<= 0 (default) or >= 0.05", spacing_m);
  if (!(margin_m >= 0 && margin_m < 5)) fail("margin_m", "in [0, 5)", margin_m);
  if (!(camera_height_m > 0 && camera_height_m < 10)) fail("camera_height_m", "in (0, 10)", camera_height_m);
  if (region && !(region->width > 0 && region->height > 0))
    fail("region", "non-empty (x1 > x0, y1 > y0)", region->width);
  view.Check();
}

double DefaultSpacingM(const drivers::sim::World& world) {
  return world.name == "robotics laboratory" ? 1.0 : 0.5;
}

std::vector<cv::Point2d> WorldGridPositions(const drivers::sim::World& world,
                                            const WorldGridOptions& options) {
  options.Check();
  const cv::Rect2d region = options.region.value_or(DefaultRegion(world));
  const double spacing = options.spacing_m > 0 ? options.spacing_m : DefaultSpacingM(world);
  // Centre the lattice in the region so both borders get the same free band.
  const int nx = static_cast<int>(std::floor((region.width - 2 * options.margin_m) / spacing + 1e-9)) + 1;
  const int ny = static_cast<int>(std::floor((region.height - 2 * options.margin_m) / spacing + 1e-9)) + 1;
  const double x0 = region.x + (region.width - (nx - 1) * spacing) / 2;
  const double y0 = region.y + (region.height - (ny - 1) * spacing) / 2;
  std::vector<cv::Point2d> positions;
  for (int j = 0; j < ny; ++j) {
    for (int i = 0; i < nx; ++i) {
      const cv::Point2d p(x0 + i * spacing, y0 + j * spacing);
      if (drivers::sim::ClearanceM(world, p, options.camera_height_m) >= options.margin_m)
        positions.push_back(p);
    }
  }
  return positions;
}

void WriteBobImageDatabase(const std::filesystem::path& folder, const std::vector<cv::Mat>& images,
                           const std::vector<navigation::GridPanorama>& panoramas, double spacing_m) {
  std::filesystem::create_directories(folder);
  double min_x = std::numeric_limits<double>::infinity(), min_y = min_x;
  for (const auto& p : panoramas)
    min_x = std::min(min_x, p.position_m.x), min_y = std::min(min_y, p.position_m.y);
  std::string csv = "X [mm], Y [mm], Z [mm], Heading [degrees], Filename, Grid X, Grid Y, Grid Z\n";
  for (size_t i = 0; i < panoramas.size(); ++i) {
    const auto& p = panoramas[i];
    const int gx = static_cast<int>(std::lround((p.position_m.x - min_x) / spacing_m));
    const int gy = static_cast<int>(std::lround((p.position_m.y - min_y) / spacing_m));
    const std::string file = fmt::format("image_{:05}_{:05}_00000.png", gx, gy);
    if (!cv::imwrite((folder / file).string(), images[i])) {
      throw FileError(fmt::format("{}: cannot write", (folder / file).string()));
    }
    csv += fmt::format("{:.1f}, {:.1f}, 0.0, {:.3f}, {}, {}, {}, 0\n", p.position_m.x * 1000,
                       p.position_m.y * 1000, p.heading_rad * 180 / M_PI, file, gx, gy);
  }
  WriteFileAtomically(folder / "database_entries.csv", csv);
  cv::FileStorage storage((folder / "database_metadata.yaml").string(), cv::FileStorage::WRITE);
  storage << "metadata"
          << "{";
  storage << "camera"
          << "{"
          << "name"
          << "robotd-sim"
          << "resolution"
          << "[" << images.at(0).cols << images.at(0).rows << "]"
          << "isPanoramic" << 1 << "}";
  storage << "needsUnwrapping" << 0 << "isRoute" << 0 << "}";
}

}  // namespace robotd::tools
