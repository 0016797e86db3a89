#pragma once
// The SIFT recognizer as a FrameRecognizer (daemon scheduler, evaluation harness): stages "features",
// "matching", "hough", "ransac", "irls", "heuristics", "homography".
#include <string>

#include "perception/frame_recognizer.h"
#include "perception/sift_recognition/sift_recognizer.h"

namespace robotd::perception {

// The stages of one Recognize call, in the order above (for callers that hold a shared, const
// SiftRecognizer, such as the daemon's workers).
std::vector<StageTime> SiftStageTimes(const SiftRecognitionStatistics& statistics);

class SiftFrameRecognizer : public FrameRecognizer {
 public:
  SiftFrameRecognizer(SiftRecognizer recognizer, std::string name)
      : recognizer_(std::move(recognizer)), name_(std::move(name)) {}
  std::string Name() const override { return name_; }
  std::vector<Detection> Recognize(const cv::Mat& frame, uint64_t frame_sequence,
                                   std::vector<StageTime>& stages) override;
  const SiftRecognizer& recognizer() const { return recognizer_; }

 private:
  SiftRecognizer recognizer_;
  std::string name_;
};

}  // namespace robotd::perception
