#pragma once
// Panorama signatures rendered in the simulated worlds for the evaluation: shots every
// `shot_step` of pan around a fixed optical centre (thesis 3.1), features detected in each shot
// and placed on the cylinder by their bearing and elevation. A stand-in for the panorama
// issue's acquisition (which sweeps the simulated PTU and base): it renders the shots directly
// with sim::RenderView, so it has no registration error and no PTU limits. Signatures are cached
// on disk by pose, so reruns cost matching only.
#include <filesystem>
#include <string>
#include <vector>

#include "drivers/sim/world.h"
#include "navigation/place_signature.h"

namespace robotd::tools::evaluate_localization {

struct PanoramaRendering {
  int width_px = 320;  // half the thesis' 640 x 480 (4x less detection time), same 45-degree field
  int height_px = 240;
  double horizontal_fov_rad = M_PI / 4;
  int shots = 10;  // 36 degrees apart: each shot keeps the features of its central 36 degrees
  double camera_height_m = 1.1;
  std::string detectors = "M+HA+HE";
};

// The signature of the panorama taken at (x, y) with the robot heading `heading_rad` (world
// frame, counter-clockwise from +x). Reads `cache_dir`/<key>.sig when present, else renders,
// detects and writes it (cache_dir empty: no cache).
navigation::PlaceSignature SimPanorama(const drivers::sim::World& world, const std::string& world_key,
                                       double x_m, double y_m, double heading_rad,
                                       const PanoramaRendering& rendering,
                                       const std::filesystem::path& cache_dir);

// The signature of one image whose optical axis is the robot's heading: bearing from the column,
// elevation from the row, for a pinhole of the given horizontal field of view (single-image mode).
navigation::PlaceSignature SignatureOfImage(const cv::Mat& image, double horizontal_fov_rad,
                                            const std::string& detectors);

// Cache files (tool-private format: raw little-endian arrays).
void WriteSignature(const std::filesystem::path& file, const navigation::PlaceSignature& signature);
bool ReadSignature(const std::filesystem::path& file, navigation::PlaceSignature* signature);

}  // namespace robotd::tools::evaluate_localization
