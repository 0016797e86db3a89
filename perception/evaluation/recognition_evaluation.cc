#include "perception/evaluation/recognition_evaluation.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <opencv2/imgcodecs.hpp>
#include <sstream>

#include "core/clock.h"

namespace robotd::perception {
namespace {

std::string Fixed(double value, int digits = 2) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.*f", digits, value);
  return buffer;
}

void CountsRow(std::ostringstream& out, const std::string& label, const DetectionCounts& c) {
  out << "| " << label << " | " << c.true_positives + c.false_negatives << " | " << c.true_positives << " | "
      << c.false_positives << " | " << Fixed(c.Recall()) << " | " << Fixed(c.Precision()) << " | "
      << Fixed(c.FMeasure()) << " |\n";
}

void CountsTable(std::ostringstream& out, const std::string& title, const std::string& column,
                 const std::vector<std::pair<std::string, DetectionCounts>>& rows) {
  out << "\n#### " << title << "\n\n| " << column << " | instances | TP | FP | recall | precision | F |\n"
      << "|---|---:|---:|---:|---:|---:|---:|\n";
  for (const auto& [label, counts] : rows) CountsRow(out, label, counts);
}

}  // namespace

double DetectionCounts::Recall() const {
  const size_t total = true_positives + false_negatives;
  return total == 0 ? 0 : static_cast<double>(true_positives) / total;
}
double DetectionCounts::Precision() const {
  const size_t total = true_positives + false_positives;
  return total == 0 ? 0 : static_cast<double>(true_positives) / total;
}
double DetectionCounts::FMeasure() const {
  const double p = Precision(), r = Recall();
  return p + r == 0 ? 0 : 2 * p * r / (p + r);
}
DetectionCounts& DetectionCounts::operator+=(const DetectionCounts& other) {
  true_positives += other.true_positives;
  false_positives += other.false_positives;
  false_negatives += other.false_negatives;
  return *this;
}

std::string ConditionName(const ImageConditions& c) {
  const int count = c.blurred + c.occluded + c.illumination;
  if (count == 0) return "normal";
  if (count == 1) return c.blurred ? "blur" : c.occluded ? "occluded" : "illumination";
  std::string name;
  if (c.blurred) name = "blur";
  if (c.occluded) name += name.empty() ? "occl" : "+occl";
  if (c.illumination) name += "+illum";
  return name;
}

RecognitionEvaluation::RecognitionEvaluation(const AnnotatedSequence& sequence, std::string recognizer_name,
                                             ScoringOptions scoring)
    : sequence_(&sequence), recognizer_name_(std::move(recognizer_name)), scoring_(scoring) {
  scoring_.Check();
}

void SequenceEvaluationOptions::Check() const { scoring.Check(); }

FrameScore RecognitionEvaluation::AddFrame(const AnnotatedFrame& frame,
                                           const std::vector<Detection>& detections,
                                           const std::vector<StageTime>& stages, double frame_ms) {
  const FrameScore score = ScoreFrame(frame, detections, scoring_);
  auto category_of = [&](const std::string& object) {
    const SequenceObject* known = sequence_->FindObject(object);
    return known != nullptr ? known->category : std::string("unknown");
  };
  for (size_t t = 0; t < frame.objects.size(); ++t) {
    const GroundTruthObject& truth = frame.objects[t];
    if (truth.ignore) continue;
    DetectionCounts counts;
    (score.truth_found[t] ? counts.true_positives : counts.false_negatives) = 1;
    overall_ += counts;
    per_object_[truth.object] += counts;
    per_category_[category_of(truth.object)] += counts;
    per_condition_[ConditionName(truth.conditions)] += counts;
  }
  for (size_t d = 0; d < detections.size(); ++d) {
    if (score.outcomes[d] == DetectionOutcome::kTruePositive) {
      true_positive_overlaps_.push_back(score.overlaps[d]);
      continue;  // counted with its instance above
    }
    if (score.outcomes[d] != DetectionOutcome::kFalsePositive) continue;
    DetectionCounts counts;
    counts.false_positives = 1;
    overall_ += counts;
    per_object_[detections[d].object] += counts;
    per_category_[category_of(detections[d].object)] += counts;
    per_condition_[ConditionName(frame.conditions)] += counts;
  }
  for (const StageTime& stage : stages) {
    if (!stage_total_ms_.contains(stage.stage)) stage_order_.push_back(stage.stage);
    stage_total_ms_[stage.stage] += stage.milliseconds;
  }
  total_ms_ += frame_ms;
  ++frames_;
  return score;
}

double RecognitionEvaluation::MeanFrameMs() const { return frames_ == 0 ? 0 : total_ms_ / frames_; }

std::vector<StageTime> RecognitionEvaluation::MeanStageMs() const {
  std::vector<StageTime> mean;
  for (const std::string& stage : stage_order_)
    mean.push_back({stage, frames_ == 0 ? 0 : stage_total_ms_.at(stage) / frames_});
  return mean;
}

double RecognitionEvaluation::TruePositiveShareAbove(double overlap) const {
  if (true_positive_overlaps_.empty()) return 0;
  const auto count = std::count_if(true_positive_overlaps_.begin(), true_positive_overlaps_.end(),
                                   [&](double o) { return o >= overlap; });
  return static_cast<double>(count) / true_positive_overlaps_.size();
}

std::string RecognitionEvaluation::FormatTables() const {
  std::ostringstream out;
  out << "### " << (recognizer_name_.empty() ? "recognizer" : recognizer_name_) << " on "
      << (sequence_->name.empty() ? "sequence" : sequence_->name) << " (" << frames_ << " frames)\n";
  CountsTable(out, "Overall (Table 5.3)", "all", {{"all", overall_}});
  out << "\nFalse positives per image: "
      << Fixed(frames_ == 0 ? 0.0 : static_cast<double>(overall_.false_positives) / frames_, 2) << "\n";
  std::vector<std::pair<std::string, DetectionCounts>> rows(per_object_.begin(), per_object_.end());
  CountsTable(out, "Per object (Table 5.4)", "object", rows);
  rows.assign(per_category_.begin(), per_category_.end());
  CountsTable(out, "Per category (Table 5.6)", "category", rows);
  // Table 5.5 order, then anything else.
  static const char* kOrder[] = {"normal",    "blur",       "occluded",   "illumination",
                                 "blur+occl", "occl+illum", "blur+illum", "blur+occl+illum"};
  rows.clear();
  for (const char* name : kOrder)
    if (const auto it = per_condition_.find(name); it != per_condition_.end()) rows.emplace_back(*it);
  CountsTable(out, "Per image condition (Table 5.5; false positives under the frame's condition)",
              "condition", rows);
  out << "\nTrue positives with overlap >= 0.8 (Fig. 5.10): " << Fixed(100 * TruePositiveShareAbove(0.8), 1)
      << "% of " << true_positive_overlaps_.size() << "\n";
  out << "\n#### Time per frame (mean)\n\n| stage | ms |\n|---|---:|\n";
  for (const StageTime& stage : MeanStageMs())
    out << "| " << stage.stage << " | " << Fixed(stage.milliseconds, 1) << " |\n";
  out << "| total (wall) | " << Fixed(MeanFrameMs(), 1) << " |\n";
  return out.str();
}

RecognitionEvaluation EvaluateSequence(
    const AnnotatedSequence& sequence, FrameRecognizer& recognizer, const SequenceEvaluationOptions& options,
    const std::function<void(const AnnotatedFrame&, const std::vector<Detection>&, const FrameScore&)>&
        on_frame) {
  options.Check();
  RecognitionEvaluation evaluation(sequence, recognizer.Name(), options.scoring);
  size_t count = 0;
  for (const AnnotatedFrame& frame : sequence.frames) {
    if (options.max_frames != 0 && count++ >= options.max_frames) break;
    const std::filesystem::path path = sequence.Resolve(frame.image);
    const cv::Mat image = cv::imread(path.string(), cv::IMREAD_COLOR);
    if (image.empty()) throw SequenceFormatError(path.string() + ": cannot read the frame image");
    std::vector<StageTime> stages;
    const auto start = std::chrono::steady_clock::now();
    const std::vector<Detection> detections = recognizer.Recognize(image, frame.sequence, stages);
    const double ms = MillisecondsSince(start);
    const FrameScore score = evaluation.AddFrame(frame, detections, stages, ms);
    if (on_frame) on_frame(frame, detections, score);
  }
  return evaluation;
}

}  // namespace robotd::perception
