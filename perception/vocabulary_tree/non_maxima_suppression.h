#pragma once
// Non-maxima suppression of overlapping detections of the same object (the thesis' future-work
// item for sliding windows, whose many overlapping windows fire on one object). Kept apart from
// the detector so results can be reported with and without it.
#include <opencv2/core.hpp>
#include <vector>

#include "perception/detection.h"

namespace robotd::perception {

// Intersection over union of two boxes, the overlap of thesis eq. 5.3; 0 for empty boxes.
double BoxOverlap(const cv::Rect2d& a, const cv::Rect2d& b);

// Greedy: the highest-scoring detection of an object suppresses every other detection of the
// same object whose overlap with it exceeds `max_overlap`; then the next survivor, and so on.
// Returns the survivors by descending score (ties keep input order). Detections of different
// objects never suppress each other.
std::vector<Detection> SuppressNonMaxima(std::vector<Detection> detections, double max_overlap = 0.5);

}  // namespace robotd::perception
