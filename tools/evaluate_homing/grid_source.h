#pragma once
// Where evaluate_homing's panoramas come from: a grid rendered in a simulated world (ideal
// unwrapped panoramas at known positions, constant heading as in thesis ch. 4.3.2), or a grid
// database on disk; and the writer that stores a rendered grid as a BoB ImageDatabase, so the
// same numbers can be reproduced from files.
#include <filesystem>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "drivers/sim/panorama_view.h"
#include "drivers/sim/world.h"
#include "navigation/homing_evaluation/grid_database.h"

namespace robotd::tools {

struct WorldGridOptions {
  double spacing_m = 0;              // <= 0: the world's default (DefaultSpacingM)
  double margin_m = 0.4;             // least clearance from any obstacle panel (robot radius + a bit)
  std::optional<cv::Rect2d> region;  // unset: the world's default region (DefaultRegion)
  double camera_height_m = 1.10;     // optical centre above the floor: CameraMount's 1.05 m + 0.05 m
  double heading_rad = 0;            // every panorama taken facing +x (constant orientation, ch. 4.3.2)
  drivers::sim::PanoramaViewOptions view;

  void Check() const;
};

// The part of a shipped world the thesis' grids covered: the free western half of the robotics
// laboratory (ch. 4.3.2: "only the half of the room is really used"), the corridor itself without
// its side room, the whole square room; the obstacles' bounding box otherwise.
cv::Rect2d DefaultRegion(const drivers::sim::World& world);
// 0.5 m in the square room and the corridor, 1 m in the laboratory (its 38 thesis panoramas over
// about 5 m x 11 m), 0.5 m otherwise.
double DefaultSpacingM(const drivers::sim::World& world);

// Grid points of the region at the spacing whose clearance to obstacles is at least margin_m.
std::vector<cv::Point2d> WorldGridPositions(const drivers::sim::World& world,
                                            const WorldGridOptions& options);

// Writes images and database_entries.csv / database_metadata.yaml in the BoB ImageDatabase grid
// format (positions in mm, heading in degrees, grid indices from the spacing).
void WriteBobImageDatabase(const std::filesystem::path& folder, const std::vector<cv::Mat>& images,
                           const std::vector<navigation::GridPanorama>& panoramas, double spacing_m);

}  // namespace robotd::tools
