#pragma once
// The scheduler's per-frame work on the real recognizers (a FrameWorker, daemon/frame_work.h):
// the SIFT recognizer and/or the vocabulary-tree recognizer on the frame, reduced first when the
// plan says so, detections mapped back to full-frame pixels. Each worker thread has its own
// instance; the models come from a shared source and may be replaced between frames (a reload).
#include <functional>
#include <memory>

#include "daemon/frame_work.h"
#include "daemon/recognition_models.h"
#include "perception/vocabulary_tree/vocabulary_tree_frame_recognizer.h"

namespace robotd {

using RecognitionModelsSource = std::function<std::shared_ptr<const RecognitionModels>()>;

class RecognitionWorker : public FrameWorker {
 public:
  explicit RecognitionWorker(RecognitionModelsSource models) : models_(std::move(models)) {}
  // Throws std::runtime_error when the models the plan needs are not loaded.
  FrameWorkResult Process(const drivers::Frame& frame, const WorkPlan& plan) override;

 private:
  RecognitionModelsSource models_;
  // The vocabulary-tree recognizer keeps per-frame state, so it is this worker's own, rebuilt
  // when the models change.
  std::shared_ptr<const RecognitionModels> vt_models_;
  std::unique_ptr<perception::VocabularyTreeFrameRecognizer> vt_;  // built on first use
  bool shares_features_ = false;  // vt_models_->SharesFeatures(), decided once per model set
};

}  // namespace robotd
