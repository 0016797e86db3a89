#include "perception/sift_recognition/sift_frame_recognizer.h"

namespace robotd::perception {

std::vector<StageTime> SiftStageTimes(const SiftRecognitionStatistics& statistics) {
  return {{"features", statistics.features_ms},
          {"matching", statistics.matching_ms},
          {"hough", statistics.hough_ms},
          {"ransac", statistics.ransac_ms},
          {"irls", statistics.irls_ms},
          {"heuristics", statistics.heuristics_ms},
          {"homography", statistics.homography_ms}};
}

std::vector<Detection> SiftFrameRecognizer::Recognize(const cv::Mat& frame, uint64_t frame_sequence,
                                                      std::vector<StageTime>& stages) {
  SiftRecognitionStatistics statistics;
  std::vector<Detection> detections = recognizer_.Recognize(frame, frame_sequence, &statistics);
  const std::vector<StageTime> times = SiftStageTimes(statistics);
  stages.insert(stages.end(), times.begin(), times.end());
  return detections;
}

}  // namespace robotd::perception
