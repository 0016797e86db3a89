#pragma once
// Which detections of a frame are right (thesis 5.2): a detection is a true positive when its
// box overlaps an unclaimed ground-truth box of the same object by IoU >= 0.5 (eq. 5.3), or, for
// an instance flagged occluded (only the visible part is annotated), by intersection over the
// ground-truth box >= 0.5 (eq. 5.4). Each ground-truth instance is claimed at most once,
// strongest detection first; further detections of it are false positives (duplicates).
#include <opencv2/core.hpp>
#include <vector>

#include "perception/detection.h"
#include "perception/evaluation/annotated_sequence.h"

namespace robotd::perception {

// eq. 5.3: |gt ∩ det| / |gt ∪ det|; 0 when either box is empty.
double IntersectionOverUnion(const cv::Rect2d& ground_truth, const cv::Rect2d& detected);
// eq. 5.4: |gt ∩ det| / |gt|; 0 when either box is empty.
double IntersectionOverGroundTruth(const cv::Rect2d& ground_truth, const cv::Rect2d& detected);

struct ScoringOptions {
  double min_overlap = 0.5;                // thesis eq. 5.3 / 5.4
  bool occluded_uses_ground_truth = true;  // eq. 5.4 for instances flagged occluded

  void Check() const;  // throws std::invalid_argument naming the field
};

// The overlap measure that applies to `truth` (eq. 5.3 or 5.4).
double DetectionOverlap(const GroundTruthObject& truth, const cv::Rect2d& detected,
                        const ScoringOptions& options = {});

enum class DetectionOutcome {
  kTruePositive,
  kFalsePositive,
  kIgnored,  // matched an instance flagged ignore: counts neither way
};

struct FrameScore {
  std::vector<DetectionOutcome> outcomes;  // per detection, in input order
  std::vector<int> matched_truth;          // per detection: ground-truth index, -1 for none
  std::vector<double> overlaps;            // per detection: overlap with its matched truth (0 for none)
  std::vector<bool> truth_found;           // per ground-truth object
};

FrameScore ScoreFrame(const AnnotatedFrame& frame, const std::vector<Detection>& detections,
                      const ScoringOptions& options = {});

}  // namespace robotd::perception
