#pragma once
// The hand-made plausibility rules of thesis ch. 5 on an estimated affine pose: reject poses whose
// x and y scales differ too much, degenerate or implausible boxes (mirrored, tiny, far larger than
// the frame, a self-crossing outline), and repeated detections of one object with too close centres.
#include <opencv2/core.hpp>
#include <cstddef>
#include <span>
#include <string_view>
#include <utility>
#include <vector>

#include "perception/sift_recognition/affine_estimation.h"

namespace robotd::perception {

struct HeuristicOptions {
  // Ratio of the shorter to the longer projected model axis (|A e1| vs |A e2|); thesis ch. 5
  // ("x and y scales below a threshold"; the value is ours: 0.3 allows ~70 degrees of slant).
  double min_axis_scale_ratio = 0.3;
  double min_box_side_px = 10;         // a smaller projected box cannot be told from noise (ours)
  double max_box_area_fraction = 4.0;  // box area / frame area; bigger is implausible (ours)
  double min_scale = 0.02;             // sqrt(|det A|): model -> frame scale range (ours)
  double max_scale = 20;
  // Two detections of one object whose outline centres are closer than this fraction of the
  // smaller outline's diagonal are one object seen twice: the weaker one is dropped (thesis ch. 5).
  double min_center_distance_fraction = 0.5;
  // Near duplicates (issue 18): a weaker detection of the same object whose bounding box lies
  // this much (intersection / its own area) inside a stronger one's is the same object again,
  // e.g. a second Hough bin with a handful of inliers on one part of it (ours).
  double max_overlap_fraction = 0.5;

  void Check() const;  // throws std::invalid_argument naming the field
};

enum class HeuristicVerdict {
  kPlausible,
  kMirrored,      // det A <= 0
  kScaleRatio,    // x/y scale ratio below the threshold
  kScaleRange,    // overall scale outside [min_scale, max_scale]
  kTooSmall,      // box side below min_box_side_px
  kTooLarge,      // box area above max_box_area_fraction of the frame
  kSelfCrossing,  // the projected outline is not a simple convex polygon
  kRepeated,      // a stronger detection of the same object has a too close centre
};
std::string_view HeuristicVerdictName(HeuristicVerdict verdict);

// Checks one pose; `outline` is the model outline (model pixels), `frame_size` the frame.
HeuristicVerdict CheckPosePlausibility(const cv::Matx23d& affine, std::span<const cv::Point2f> outline,
                                       cv::Size frame_size, const HeuristicOptions& options = {});

// A detection candidate for the repeated-object rule.
struct PlacedHypothesis {
  int object = 0;                    // object identity (same value = same object)
  std::vector<cv::Point2d> outline;  // projected outline, frame pixels
  double strength = 0;               // e.g. inlier count; stronger wins
};

// Indices of the hypotheses kept by the repeated-object rule, strongest first (ties: lower index).
std::vector<int> SuppressRepeatedObjects(std::span<const PlacedHypothesis> hypotheses,
                                         const HeuristicOptions& options = {});

// How many places the frame points of the correspondences `indices` of `points` occupy, when a
// point within `radius_px` of a counted one is the same place (greedy, in index order); counting
// stops at `enough`. radius_px <= 0 counts every index. Non-finite points are not counted. For
// the rule that a pose's inliers lie at min_matches distinct places (SiftRecognizerOptions).
size_t DistinctFrameLocations(std::span<const PointCorrespondence> points, std::span<const int> indices,
                              double radius_px, size_t enough);

// Which of the (model feature frame, frame feature frame) pairs (indices, ascending) agree with the affine pose in
// orientation and scale (Lowe 2004 sec. 7): with R = F_frame^-1 A F_model, the identity for a
// perfect match, the nearest rotation to R turns by at most `max_orientation_error_rad` and
// sqrt(det R) lies within a factor `max_scale_error_factor` of 1. Frames as Feature::Frame().
std::vector<int> AgreeingFrames(const cv::Matx23d& affine, std::span<const std::pair<cv::Matx22f, cv::Matx22f>> frames,
                                double max_orientation_error_rad, double max_scale_error_factor);

}  // namespace robotd::perception
