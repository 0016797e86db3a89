#pragma once
// A picture of the topological map for people: nodes laid out by their pose hints, edges
// (grey when not traversable, with their length), each node with its name and its panorama
// thumbnail.
#include <filesystem>
#include <opencv2/core.hpp>

#include "navigation/topological_map.h"

namespace robotd::navigation {

struct MapRenderOptions {
  int width_px = 1400;  // canvas (chosen: readable thumbnails for a handful of rooms)
  int height_px = 1000;
  int thumbnail_width_px = 240;  // each node's panorama, drawn below its dot
  int margin_px = 40;
  void Check() const;
};

cv::Mat RenderMap(const TopologicalMap& map, const MapRenderOptions& options = {});
// Renders and writes a PNG; throws FileError naming the file when it cannot be written.
void WriteMapPng(const TopologicalMap& map, const std::filesystem::path& path,
                 const MapRenderOptions& options = {});

}  // namespace robotd::navigation
