#pragma once
// What a recognizer reports for one object found in one frame. The SIFT recognizer (ch. 5) and
// the vocabulary-tree recognizer (ch. 6) both produce it, so one harness scores both.
#include <cstdint>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace robotd::perception {

enum class RecognitionMethod { kSift, kVocabularyTree };

struct Detection {
  std::string object;              // name of the object in the database
  cv::Rect2d box;                  // axis-aligned bounding box in frame pixels
  std::vector<cv::Point2d> outline;  // projected model outline (4 corners) when a pose is known
  cv::Matx23d affine = cv::Matx23d::eye();  // model -> frame, when the method estimates one
  bool has_affine = false;
  int inliers = 0;                 // supporting matches (SIFT) or features in the window (VT)
  double score = 0;                // method-specific confidence, higher is better
  RecognitionMethod method = RecognitionMethod::kSift;
  uint64_t frame_sequence = 0;
};

}  // namespace robotd::perception
