#pragma once
// The seam between the scheduler and the recognizers (DESIGN.md "Data flow" 2-3): the scheduler
// decides what to run on a frame (a WorkPlan) and a FrameWorker runs it, returning what it found
// and how long each stage took. One FrameWorker per worker thread, so a worker may keep state
// (the vocabulary-tree recognizer's last windows) without locks.
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "drivers/frame.h"
#include "perception/detection.h"
#include "perception/frame_recognizer.h"

namespace robotd {

struct WorkPlan {
  std::string method;  // "sift", "vt" or "both" (the method selector of issue 16 plugs in here)
  double scale = 1;    // the frame is reduced by this factor first (1 = full size)
};

struct FrameWorkResult {
  std::vector<perception::Detection> detections;  // in full-frame pixels, whatever the scale
  // Stage names are "<method>.<stage>" ("sift.features", "vt.words"), plus "resize" when scaled.
  std::vector<perception::StageTime> stages;
};

class FrameWorker {
 public:
  virtual ~FrameWorker() = default;
  // Throws on failure (no models, a broken frame); the scheduler counts it and goes on.
  virtual FrameWorkResult Process(const drivers::Frame& frame, const WorkPlan& plan) = 0;
};

using FrameWorkerFactory = std::function<std::unique_ptr<FrameWorker>()>;

}  // namespace robotd
