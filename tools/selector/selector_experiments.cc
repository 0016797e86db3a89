#include "tools/selector/selector_experiments.h"

#include <algorithm>
#include <memory>
#include <opencv2/ml.hpp>
#include <sstream>

namespace robotd::tools {

namespace selector_experiments {

using namespace perception;

double Percent(size_t part, size_t whole) { return whole == 0 ? 0 : 100.0 * part / whole; }

double PolicyCostMs(const LabelledFrame& frame, AttributeSet set) {
  return frame.statistics_cpu_ms + (set == AttributeSet::kMeanStdDog ? frame.dog_cpu_ms : 0);
}

// The attribute vectors of `frames` scaled to [0, 1] by the training range (k-NN distances and
// tree splits on comparable axes).
struct Scaling {
  std::vector<double> low, span;
  cv::Mat Row(const LabelledFrame& frame, AttributeSet set, AttributeImage image) const {
    const std::vector<double> values = SelectorAttributes(frame.attributes, set, image);
    cv::Mat row(1, static_cast<int>(values.size()), CV_32F);
    for (size_t a = 0; a < values.size(); ++a)
      row.at<float>(0, static_cast<int>(a)) = float((values[a] - low[a]) / span[a]);
    return row;
  }
};

Scaling FitScaling(const std::vector<LabelledFrame>& frames, AttributeSet set, AttributeImage image) {
  Scaling scaling;
  for (const LabelledFrame& frame : frames) {
    const std::vector<double> v = SelectorAttributes(frame.attributes, set, image);
    if (scaling.low.empty()) {
      scaling.low = v;
      scaling.span = v;
    }
    for (size_t a = 0; a < v.size(); ++a) {
      scaling.low[a] = std::min(scaling.low[a], v[a]);
      scaling.span[a] = std::max(scaling.span[a], v[a]);  // the high, for now
    }
  }
  for (size_t a = 0; a < scaling.low.size(); ++a)
    scaling.span[a] = std::max(1e-9, scaling.span[a] - scaling.low[a]);
  return scaling;
}

// A binary OpenCV classifier; a training set of one class gives that class.
struct BinaryModel {
  cv::Ptr<cv::ml::StatModel> model;
  int constant = -1;  // >= 0: the only class seen
  int Predict(const cv::Mat& row) const { return constant >= 0 ? constant : cvRound(model->predict(row)); }
};

BinaryModel TrainBinary(const std::vector<cv::Mat>& rows, const std::vector<int>& labels,
                        const PolicySettings& settings) {
  BinaryModel binary;
  if (rows.empty()) {
    binary.constant = 0;
    return binary;
  }
  if (std::all_of(labels.begin(), labels.end(), [&](int l) { return l == labels.front(); })) {
    binary.constant = labels.front();
    return binary;
  }
  cv::Mat samples, responses(static_cast<int>(labels.size()), 1, CV_32S);
  cv::vconcat(rows, samples);
  for (size_t i = 0; i < labels.size(); ++i) responses.at<int>(static_cast<int>(i)) = labels[i];
  if (settings.kind == PolicyKind::kNearestNeighbors) {
    auto knn = cv::ml::KNearest::create();
    knn->setDefaultK(std::min<int>(settings.neighbors, samples.rows));
    knn->setIsClassifier(true);
    knn->train(samples, cv::ml::ROW_SAMPLE, responses);
    binary.model = knn;
  } else {
    auto tree = cv::ml::DTrees::create();
    tree->setMaxDepth(settings.max_depth);
    tree->setMinSampleCount(2);
    tree->setCVFolds(
        0);  // no pruning by internal cross-validation (OpenCV's cv-fold pruning needs >= 2 per class)
    tree->setUseSurrogates(false);
    tree->train(samples, cv::ml::ROW_SAMPLE, responses);
    binary.model = tree;
  }
  return binary;
}

}  // namespace selector_experiments

const char* PolicyKindName(PolicyKind kind) {
  switch (kind) {
    case PolicyKind::kQLearning:
      return "Q-learning";
    case PolicyKind::kNearestNeighbors:
      return "k-NN";
    case PolicyKind::kDecisionTree:
      return "decision tree";
  }
  return "?";
}

std::string PolicySettings::Describe() const {
  std::ostringstream out;
  out << PolicyKindName(kind) << " " << perception::AttributeSetName(attributes) << " "
      << perception::AttributeImageName(image);
  if (kind == PolicyKind::kQLearning) out << " " << bins << " bins, analyse weight " << analyse_weight;
  if (kind == PolicyKind::kNearestNeighbors) out << " k " << neighbors;
  if (kind == PolicyKind::kDecisionTree) out << " depth " << max_depth;
  return out.str();
}

perception::MethodSelector TrainSelector(const std::vector<LabelledFrame>& training,
                                         const PolicySettings& settings) {
  std::vector<perception::SelectorSample> samples;
  for (const LabelledFrame& frame : training) samples.push_back({frame.attributes, frame.label});
  perception::MethodSelectorOptions options;
  options.attributes = settings.attributes;
  options.image = settings.image;
  options.bins = settings.bins;
  options.analyse_weight = settings.analyse_weight;
  options.learning.seed = settings.seed;
  return perception::MethodSelector::Train(samples, options);
}

FramePolicy TrainPolicy(const std::vector<LabelledFrame>& training, const PolicySettings& settings) {
  using namespace perception;
  FramePolicy policy;
  policy.name = settings.Describe();
  const AttributeSet set = settings.attributes;
  policy.cost_ms = [set](const LabelledFrame& frame) {
    return selector_experiments::PolicyCostMs(frame, set);
  };
  if (settings.kind == PolicyKind::kQLearning) {
    auto selector = std::make_shared<const MethodSelector>(TrainSelector(training, settings));
    policy.analyse = [selector](const LabelledFrame& frame) { return selector->Analyse(frame.attributes); };
    policy.method = [selector](const LabelledFrame& frame) { return selector->Method(frame.attributes); };
    return policy;
  }
  const selector_experiments::Scaling scaling =
      selector_experiments::FitScaling(training, set, settings.image);
  std::vector<cv::Mat> rows1, rows2;
  std::vector<int> labels1, labels2;
  for (const LabelledFrame& frame : training) {
    const cv::Mat row = scaling.Row(frame, set, settings.image);
    rows1.push_back(row);
    labels1.push_back(frame.label == FrameLabel::kBackground ? 0 : 1);
    if (frame.label == FrameLabel::kSift || frame.label == FrameLabel::kVocabularyTree) {
      rows2.push_back(row);
      labels2.push_back(frame.label == FrameLabel::kVocabularyTree ? 1 : 0);
    }
  }
  auto stage1 = std::make_shared<selector_experiments::BinaryModel>(
      selector_experiments::TrainBinary(rows1, labels1, settings));
  auto stage2 = std::make_shared<selector_experiments::BinaryModel>(
      selector_experiments::TrainBinary(rows2, labels2, settings));
  const AttributeImage image = settings.image;
  policy.analyse = [stage1, scaling, set, image](const LabelledFrame& frame) {
    return stage1->Predict(scaling.Row(frame, set, image)) == 1;
  };
  policy.method = [stage2, scaling, set, image](const LabelledFrame& frame) {
    return stage2->Predict(scaling.Row(frame, set, image)) == 1 ? SelectorDecision::kVocabularyTree
                                                                : SelectorDecision::kSift;
  };
  return policy;
}

FramePolicy AlwaysPolicy(perception::SelectorDecision decision) {
  FramePolicy policy;
  policy.name = std::string("always ") + perception::DecisionName(decision);
  policy.analyse = [](const LabelledFrame&) { return true; };
  policy.method = [decision](const LabelledFrame&) { return decision; };
  policy.cost_ms = [](const LabelledFrame&) { return 0.0; };
  return policy;
}

void StageCounts::Add(const StageCounts& o) {
  background += o.background, background_discarded += o.background_discarded;
  objects += o.objects, objects_discarded += o.objects_discarded;
  sift += o.sift, sift_as_sift += o.sift_as_sift;
  vt += o.vt, vt_as_sift += o.vt_as_sift;
}
double StageCounts::BackCorrect() const {
  return selector_experiments::Percent(background_discarded, background);
}
double StageCounts::BackIncorrect() const {
  return selector_experiments::Percent(objects_discarded, objects);
}
double StageCounts::LoweCorrect() const { return selector_experiments::Percent(sift_as_sift, sift); }
double StageCounts::LoweIncorrect() const { return selector_experiments::Percent(vt_as_sift, vt); }
double StageCounts::VtCorrect() const { return selector_experiments::Percent(vt - vt_as_sift, vt); }
double StageCounts::BalancedAccuracy() const {
  return (BackCorrect() + (100 - BackIncorrect()) + LoweCorrect() + VtCorrect()) / 4;
}

void EndToEnd::Add(const EndToEnd& o) {
  frames += o.frames, discarded += o.discarded, sift += o.sift, vt += o.vt;
  true_positives += o.true_positives, false_positives += o.false_positives,
      false_negatives += o.false_negatives;
  cpu_ms += o.cpu_ms, policy_cpu_ms += o.policy_cpu_ms;
}
double EndToEnd::Recall() const {
  return true_positives + false_negatives == 0 ? 0
                                               : double(true_positives) / (true_positives + false_negatives);
}
double EndToEnd::Precision() const {
  return true_positives + false_positives == 0 ? 0
                                               : double(true_positives) / (true_positives + false_positives);
}
double EndToEnd::FMeasure() const {
  const double r = Recall(), p = Precision();
  return r + p == 0 ? 0 : 2 * r * p / (r + p);
}

FoldResult Apply(const FramePolicy& policy, const std::vector<LabelledFrame>& test) {
  using perception::FrameLabel;
  using perception::SelectorDecision;
  FoldResult result;
  StageCounts& s = result.stages;
  EndToEnd& e = result.end_to_end;
  for (const LabelledFrame& frame : test) {
    const bool analyse = policy.analyse(frame);
    const SelectorDecision method = policy.method(frame);
    if (frame.label == FrameLabel::kBackground) {
      ++s.background;
      s.background_discarded += !analyse;
    } else {
      ++s.objects;
      s.objects_discarded += !analyse;
    }
    if (frame.label == FrameLabel::kSift) {
      ++s.sift;
      s.sift_as_sift += method == SelectorDecision::kSift;
    } else if (frame.label == FrameLabel::kVocabularyTree) {
      ++s.vt;
      s.vt_as_sift += method == SelectorDecision::kSift;
    }
    ++e.frames;
    const double own = policy.cost_ms(frame);
    e.policy_cpu_ms += own;
    e.cpu_ms += own;
    if (!analyse) {
      ++e.discarded;
      e.false_negatives += static_cast<size_t>(frame.scored_instances);
      continue;
    }
    const MethodOutcome& outcome = method == SelectorDecision::kSift ? frame.sift : frame.vt;
    ++(method == SelectorDecision::kSift ? e.sift : e.vt);
    e.true_positives += static_cast<size_t>(outcome.true_positives);
    e.false_positives += static_cast<size_t>(outcome.false_positives);
    e.false_negatives += static_cast<size_t>(outcome.false_negatives);
    e.cpu_ms += outcome.cpu_ms;
  }
  return result;
}

std::vector<std::string> SequenceNames(const std::vector<LabelledFrame>& frames) {
  std::vector<std::string> names;
  for (const LabelledFrame& frame : frames)
    if (std::find(names.begin(), names.end(), frame.sequence) == names.end()) names.push_back(frame.sequence);
  return names;
}

std::vector<LabelledFrame> FramesOf(const std::vector<LabelledFrame>& frames,
                                    const std::vector<std::string>& names) {
  std::vector<LabelledFrame> selected;
  for (const LabelledFrame& frame : frames)
    if (std::find(names.begin(), names.end(), frame.sequence) != names.end()) selected.push_back(frame);
  return selected;
}

FoldResult LeaveOneOut(const std::vector<LabelledFrame>& frames,
                       const std::function<FramePolicy(const std::vector<LabelledFrame>&)>& make,
                       std::vector<std::pair<std::string, FoldResult>>* per_sequence) {
  FoldResult total;
  for (const std::string& held_out : SequenceNames(frames)) {
    std::vector<LabelledFrame> training, test;
    for (const LabelledFrame& frame : frames) (frame.sequence == held_out ? test : training).push_back(frame);
    const FoldResult fold = Apply(make(training), test);
    total.stages.Add(fold.stages);
    total.end_to_end.Add(fold.end_to_end);
    if (per_sequence != nullptr) per_sequence->emplace_back(held_out, fold);
  }
  return total;
}

}  // namespace robotd::tools
