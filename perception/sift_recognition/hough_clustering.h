#pragma once
// Generalized Hough transform over the similarity pose (object view, x, y, orientation, scale)
// that each feature match predicts (Lowe 2004 sec. 7.3, thesis ch. 5). Bins are broad: 30 degrees
// of orientation, a factor 2 of scale and a quarter of the projected model size in location;
// each match votes for the 2 nearest bins in every dimension (16 bins). Optionally only local
// maxima among the neighbouring bins are kept (non-maxima suppression, thesis Table 5.1).
#include <cstdint>
#include <numbers>
#include <opencv2/core.hpp>
#include <span>
#include <vector>

namespace robotd::perception {

// One feature match in the terms the Hough transform needs: where the feature is in the model
// view and in the frame, with its scale (pixels) and orientation (radians) in both.
struct PoseVote {
  uint32_t view = 0;  // index into the `views` geometry passed alongside
  cv::Point2f model_position;
  float model_scale = 1;
  float model_orientation_rad = 0;
  cv::Point2f frame_position;
  float frame_scale = 1;
  float frame_orientation_rad = 0;
};

// What the transform needs to know of each model view.
struct HoughViewGeometry {
  cv::Point2f center;  // reference point whose projection is binned (the outline's centre), model pixels
  float size_px = 1;   // largest side of the model outline, pixels
};

struct HoughOptions {
  double orientation_bin_rad = 30.0 * std::numbers::pi / 180.0;  // Lowe 2004 sec. 7.3
  double scale_bin_factor = 2.0;                                 // one bin per factor 2; Lowe 2004
  double location_bin_fraction = 0.25;  // of the projected model size (largest side); Lowe 2004
  int min_votes = 3;                    // thesis ch. 5: three matches fix an affine pose (Fig. 5.8 varies it)
  bool non_maxima_suppression = true;   // thesis Table 5.1; all six Table 5.2 configurations use it

  void Check() const;  // throws std::invalid_argument naming the field
};

struct HoughCluster {
  uint32_t view = 0;
  std::vector<int> votes;  // indices into the input votes, ascending
  // The bin's pose: (scale bin, orientation bin, x bin, y bin) for tests and diagnostics.
  int scale_bin = 0, orientation_bin = 0, x_bin = 0, y_bin = 0;
};

// Clusters, largest first (ties: lower view, then bin order). A vote whose view is out of range,
// or whose scales are not positive, throws std::invalid_argument (programming error of the caller
// turned into a clear message). Pure.
std::vector<HoughCluster> ClusterPoseVotes(std::span<const PoseVote> votes,
                                           std::span<const HoughViewGeometry> views,
                                           const HoughOptions& options = {});

}  // namespace robotd::perception
