#pragma once
// Recognition in the daemon's protocol (docs/protocol.md): the fixed method policy the scheduler
// asks each frame, the `detections` events its results become (with the PTU and base pose at
// exposure, so a client can place an object in the world), and the commands `objects.list`,
// `objects.reload` and `recognize` (one frame, or a client's image file; its answer comes as a
// `recognize` event to the requesting client, optionally with the frame and its detections drawn
// to a PNG in <data_dir>/recognitions).
#include <atomic>
#include <filesystem>

#include "daemon/command_registry.h"
#include "daemon/device_ownership.h"
#include "daemon/event_hub.h"
#include "daemon/file_access.h"
#include "daemon/recognition_model_store.h"
#include "daemon/scheduler.h"

namespace robotd {

inline constexpr const char* kRecognizeStream = "recognize";  // answers to `recognize`, to the requester only

// A frame's detections as the `detections` stream and `recognize` publish them.
protocol::Json DetectionsJson(const drivers::Frame& frame, const WorkPlan& plan,
                              const FrameWorkResult& result);
// The frame with every detection's outline (or box) and name drawn on it, BGR.
cv::Mat DrawDetections(const cv::Mat& frame, const std::vector<perception::Detection>& detections);

class RecognitionCommands {
 public:
  // `files` says which image files `recognize path=...` may read; the drawn pictures go to
  // <data_dir>/recognitions.
  RecognitionCommands(RecognitionModelStore& models, EventHub& events, const DeviceOwnership& ownership,
                      const FileAccess& files);

  // What the scheduler asks per frame: the configured policy while its models are loaded and
  // no navigation goal holds the pan-tilt unit or the base (then the navigator's panorama shots
  // and localization get the CPU; a `recognize` request still runs).
  MethodPolicy Policy();
  FrameWorkerFactory Workers();
  FrameResultSink Sink();

  void Register(CommandRegistry& commands, Scheduler& scheduler);

 private:
  RecognitionModelStore& models_;
  EventHub& events_;
  const DeviceOwnership& ownership_;
  const FileAccess& files_;
  std::atomic<uint64_t> next_request_{1};
};

}  // namespace robotd
