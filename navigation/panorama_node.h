#pragma once
// A map node from a panorama taken where the robot stands: its signature, a thumbnail of the
// stitched image, the odometry pose as the pose hint and its heading as the heading at capture.
#include <optional>
#include <string>

#include "drivers/base.h"
#include "navigation/panorama.h"
#include "navigation/topological_map.h"

namespace robotd::navigation {

MapNode NodeFromPanorama(std::string name, const Panorama& panorama, const cv::Mat& stitched,
                         const drivers::Pose2D& odometry, double capture_time_s,
                         std::optional<drivers::Pose2D> true_pose = std::nullopt,
                         int thumbnail_width_px = 480);

}  // namespace robotd::navigation
