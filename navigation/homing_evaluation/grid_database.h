#pragma once
// Grids of panoramas with known positions, for the evaluation of ALV homing (thesis ch. 4.3.2:
// panoramas on a grid, home vectors between all pairs). Two file formats:
// - BoB robotics' ImageDatabase grid format, the format of the public ant-world and Sussex
//   panoramic databases: a folder with `database_entries.csv` (header `X [mm], Y [mm], Z [mm],
//   Heading [degrees], Filename, Grid X, Grid Y, Grid Z`; extra columns ignored) and
//   `database_metadata.yaml` (an OpenCV FileStorage file: metadata.camera.resolution [w, h],
//   metadata.needsUnwrapping, metadata.isRoute).
// - A plain CSV, one panorama a line: `file, x_m, y_m, heading_deg` (an optional header line whose
//   first field is not a number; '#' comments); files relative to the CSV's folder.
#include <filesystem>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace robotd::navigation {

struct GridPanorama {
  std::filesystem::path image_file;
  cv::Point2d position_m;
  double heading_rad = 0;  // robot heading when the panorama was taken (counter-clockwise)
  std::string label;       // "gx,gy" for BoB grids, the file stem otherwise
};

struct GridDatabase {
  std::string name;
  std::vector<GridPanorama> panoramas;
  cv::Size resolution;  // from the metadata when given (0x0 otherwise)
  bool needs_unwrapping = false;
};

// Throws FileError (core/atomic_file.h) naming the file and line for a missing file, a missing
// column or an unreadable number.
GridDatabase ReadBobImageDatabase(const std::filesystem::path& folder);
GridDatabase ReadPanoramaCsv(const std::filesystem::path& csv_file);

}  // namespace robotd::navigation
