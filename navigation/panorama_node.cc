#include "navigation/panorama_node.h"

#include "navigation/panorama_stitching.h"

namespace robotd::navigation {

MapNode NodeFromPanorama(std::string name, const Panorama& panorama, const cv::Mat& stitched,
                         const drivers::Pose2D& odometry, double capture_time_s,
                         std::optional<drivers::Pose2D> true_pose, int thumbnail_width_px) {
  MapNode node;
  node.name = std::move(name);
  node.signature = panorama.signature;
  if (!stitched.empty()) node.thumbnail = PanoramaThumbnail(stitched, thumbnail_width_px);
  node.heading_rad = odometry.theta_rad;
  node.capture_time_s = capture_time_s;
  node.pose_hint = odometry;
  node.true_pose = true_pose;
  return node;
}

}  // namespace robotd::navigation
