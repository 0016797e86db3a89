#pragma once
// Accumulates the scores of a recognizer over an annotated sequence and prints the thesis'
// tables: recall / precision / f-measure (eq. 5.1) per object (Table 5.4), per object category
// (Table 5.6), per image condition (Table 5.5) and overall (Table 5.3), the share of true
// positives by overlap (Fig. 5.10) and the time per frame by stage.
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "perception/evaluation/annotated_sequence.h"
#include "perception/evaluation/detection_scoring.h"
#include "perception/frame_recognizer.h"

namespace robotd::perception {

struct DetectionCounts {
  size_t true_positives = 0;
  size_t false_positives = 0;
  size_t false_negatives = 0;
  double Recall() const;     // TP / (TP + FN); 0 when there was nothing to find
  double Precision() const;  // TP / (TP + FP); 0 when nothing was reported
  double FMeasure() const;   // eq. 5.1; 0 when precision + recall is 0
  DetectionCounts& operator+=(const DetectionCounts& other);
};

// Table 5.5 row names: "normal", "blur", "occluded", "illumination", "blur+occl", "occl+illum",
// "blur+illum", "blur+occl+illum".
std::string ConditionName(const ImageConditions& conditions);

class RecognitionEvaluation {
 public:
  explicit RecognitionEvaluation(const AnnotatedSequence& sequence, std::string recognizer_name = "",
                                 ScoringOptions scoring = {});

  // Scores one frame. A true positive and a missed instance count under the instance's
  // conditions; a false positive under the frame's conditions (it belongs to no instance).
  FrameScore AddFrame(const AnnotatedFrame& frame, const std::vector<Detection>& detections,
                      const std::vector<StageTime>& stages = {}, double frame_ms = 0);

  const DetectionCounts& overall() const { return overall_; }
  const std::map<std::string, DetectionCounts>& per_object() const { return per_object_; }
  const std::map<std::string, DetectionCounts>& per_category() const { return per_category_; }
  const std::map<std::string, DetectionCounts>& per_condition() const { return per_condition_; }
  size_t frames() const { return frames_; }
  double MeanFrameMs() const;
  // Mean milliseconds per frame of each stage, in first-seen order.
  std::vector<StageTime> MeanStageMs() const;
  // Share of true positives whose overlap is at least `overlap` (Fig. 5.10).
  double TruePositiveShareAbove(double overlap) const;

  // Markdown tables of everything above.
  std::string FormatTables() const;

 private:
  const AnnotatedSequence* sequence_;
  std::string recognizer_name_;
  ScoringOptions scoring_;
  DetectionCounts overall_;
  std::map<std::string, DetectionCounts> per_object_, per_category_, per_condition_;
  std::vector<double> true_positive_overlaps_;
  std::vector<std::string> stage_order_;
  std::map<std::string, double> stage_total_ms_;
  double total_ms_ = 0;
  size_t frames_ = 0;
};

struct SequenceEvaluationOptions {
  ScoringOptions scoring;
  size_t max_frames = 0;  // 0 = all

  void Check() const;  // throws std::invalid_argument naming the field
};

// Reads each frame image (throws SequenceFormatError naming an unreadable one), runs the
// recognizer, scores. `on_frame` (optional) sees each frame's detections and score.
RecognitionEvaluation EvaluateSequence(
    const AnnotatedSequence& sequence, FrameRecognizer& recognizer,
    const SequenceEvaluationOptions& options = {},
    const std::function<void(const AnnotatedFrame&, const std::vector<Detection>&, const FrameScore&)>&
        on_frame = {});

}  // namespace robotd::perception
