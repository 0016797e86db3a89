#include "perception/evaluation/detection_scoring.h"

#include <algorithm>
#include <numeric>

#include "core/options_check.h"

namespace robotd::perception {

void ScoringOptions::Check() const {
  OptionsCheck("ScoringOptions")
      .That(min_overlap > 0 && min_overlap <= 1, "min_overlap",
            "must be in (0, 1], got " + FormatOptionNumber(min_overlap));
}

double IntersectionOverUnion(const cv::Rect2d& ground_truth, const cv::Rect2d& detected) {
  if (ground_truth.area() <= 0 || detected.area() <= 0) return 0;
  const double intersection = (ground_truth & detected).area();
  return intersection / (ground_truth.area() + detected.area() - intersection);
}

double IntersectionOverGroundTruth(const cv::Rect2d& ground_truth, const cv::Rect2d& detected) {
  if (ground_truth.area() <= 0 || detected.area() <= 0) return 0;
  return (ground_truth & detected).area() / ground_truth.area();
}

double DetectionOverlap(const GroundTruthObject& truth, const cv::Rect2d& detected,
                        const ScoringOptions& options) {
  if (truth.conditions.occluded && options.occluded_uses_ground_truth)
    return IntersectionOverGroundTruth(truth.box, detected);
  return IntersectionOverUnion(truth.box, detected);
}

FrameScore ScoreFrame(const AnnotatedFrame& frame, const std::vector<Detection>& detections,
                      const ScoringOptions& options) {
  options.Check();
  FrameScore score;
  score.outcomes.assign(detections.size(), DetectionOutcome::kFalsePositive);
  score.matched_truth.assign(detections.size(), -1);
  score.overlaps.assign(detections.size(), 0.0);
  score.truth_found.assign(frame.objects.size(), false);
  std::vector<int> order(detections.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](int a, int b) { return detections[a].score > detections[b].score; });
  for (int d : order) {
    int best = -1;
    double best_overlap = 0;
    bool matches_ignored = false;
    for (size_t t = 0; t < frame.objects.size(); ++t) {
      const GroundTruthObject& truth = frame.objects[t];
      if (truth.object != detections[d].object) continue;
      const double overlap = DetectionOverlap(truth, detections[d].box, options);
      if (overlap < options.min_overlap) continue;
      if (truth.ignore) {
        matches_ignored = true;
        continue;
      }
      if (score.truth_found[t] || overlap <= best_overlap) continue;
      best = static_cast<int>(t);
      best_overlap = overlap;
    }
    if (best >= 0) {
      score.truth_found[best] = true;
      score.outcomes[d] = DetectionOutcome::kTruePositive;
      score.matched_truth[d] = best;
      score.overlaps[d] = best_overlap;
    } else if (matches_ignored) {
      score.outcomes[d] = DetectionOutcome::kIgnored;
    }
  }
  return score;
}

}  // namespace robotd::perception
