#include "perception/sift_recognition/sift_frame_recognizer.h"

namespace robotd::perception {

std::vector<Detection> SiftFrameRecognizer::Recognize(const cv::Mat& frame, uint64_t frame_sequence,
                                                      std::vector<StageTime>& stages) {
  SiftRecognitionStatistics statistics;
  std::vector<Detection> detections = recognizer_.Recognize(frame, frame_sequence, &statistics);
  stages.push_back({"features", statistics.features_ms});
  stages.push_back({"matching", statistics.matching_ms});
  stages.push_back({"hough", statistics.hough_ms});
  stages.push_back({"ransac", statistics.ransac_ms});
  stages.push_back({"irls", statistics.irls_ms});
  stages.push_back({"heuristics", statistics.heuristics_ms});
  stages.push_back({"homography", statistics.homography_ms});
  return detections;
}

}  // namespace robotd::perception
