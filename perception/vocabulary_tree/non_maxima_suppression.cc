#include "perception/vocabulary_tree/non_maxima_suppression.h"

#include <algorithm>

namespace robotd::perception {

double BoxOverlap(const cv::Rect2d& a, const cv::Rect2d& b) {
  const double intersection = (a & b).area();
  const double union_area = a.area() + b.area() - intersection;
  return union_area > 0 ? intersection / union_area : 0.0;
}

std::vector<Detection> SuppressNonMaxima(std::vector<Detection> detections, double max_overlap) {
  std::stable_sort(detections.begin(), detections.end(),
                   [](const Detection& a, const Detection& b) { return a.score > b.score; });
  std::vector<Detection> kept;
  for (Detection& candidate : detections) {
    const bool suppressed = std::any_of(kept.begin(), kept.end(), [&](const Detection& winner) {
      return winner.object == candidate.object && BoxOverlap(winner.box, candidate.box) > max_overlap;
    });
    if (!suppressed) kept.push_back(std::move(candidate));
  }
  return kept;
}

}  // namespace robotd::perception
