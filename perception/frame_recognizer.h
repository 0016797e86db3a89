#pragma once
// What the daemon's scheduler and the offline evaluation harness run: anything that turns a frame
// into Detections and says how long each of its stages took. The SIFT recognizer
// (sift_recognition/sift_frame_recognizer.h) and the vocabulary-tree recognizer plug in by
// implementing this; it lives in perception/ so the recognizers never depend on the harness.
#include <cstdint>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "perception/detection.h"

namespace robotd::perception {

struct StageTime {
  std::string stage;        // e.g. "features", "matching"
  double milliseconds = 0;  // wall time of the stage for one frame
};

class FrameRecognizer {
 public:
  virtual ~FrameRecognizer() = default;
  // Shown in reports, e.g. "sift:config4".
  virtual std::string Name() const = 0;
  // Detections in an 8-bit grey or BGR frame; appends one StageTime per stage (same stage names,
  // same order, every frame).
  virtual std::vector<Detection> Recognize(const cv::Mat& frame, uint64_t frame_sequence,
                                           std::vector<StageTime>& stages) = 0;
};

}  // namespace robotd::perception
