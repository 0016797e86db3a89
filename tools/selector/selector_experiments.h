#pragma once
// The evaluation of thesis 7.4 on labelled frames (frame_labels.h): leave-one-out over sequences,
// Tables 7.1 / 7.2 (correct and incorrect decisions per stage) for each attribute set on the full
// and the 10 x 10 image, the same for plain classifiers on the same attributes (OpenCV's k-NN and
// decision tree) and the fixed policies, and the end-to-end comparison: recognition F-measure and
// mean CPU per frame when each frame runs what the policy chose (the recognizers' results on that
// frame are the ones measured while labelling, so every policy sees the same detections).
#include <functional>
#include <string>
#include <vector>

#include "perception/method_selection/method_selector.h"
#include "tools/selector/frame_labels.h"

namespace robotd::tools {

// A two-stage policy trained on some frames: stage 1, stage 2, and the CPU it costs per frame.
struct FramePolicy {
  std::string name;
  std::function<bool(const LabelledFrame&)> analyse;
  std::function<perception::SelectorDecision(const LabelledFrame&)> method;
  std::function<double(const LabelledFrame&)> cost_ms;  // the policy's own cost (attributes)
};

enum class PolicyKind { kQLearning, kNearestNeighbors, kDecisionTree };
const char* PolicyKindName(PolicyKind kind);  // "Q-learning", "k-NN", "decision tree"

struct PolicySettings {
  PolicyKind kind = PolicyKind::kQLearning;
  perception::AttributeSet attributes = perception::AttributeSet::kMeanStdEntropy;
  perception::AttributeImage image = perception::AttributeImage::kReduced;
  int bins = 12;              // Q-learning
  double analyse_weight = 1;  // Q-learning, stage 1 (MethodSelectorOptions)
  int neighbors = 5;          // k-NN
  int max_depth = 5;          // decision tree
  uint64_t seed = 1;          // Q-learning
  std::string Describe() const;
};

// The Q-learning selector of `settings` trained on `training`.
perception::MethodSelector TrainSelector(const std::vector<LabelledFrame>& training,
                                         const PolicySettings& settings);
// Trains the policy on `training`.
FramePolicy TrainPolicy(const std::vector<LabelledFrame>& training, const PolicySettings& settings);
FramePolicy AlwaysPolicy(perception::SelectorDecision decision);  // fixed: always SIFT / always VT

// Tables 7.1 / 7.2 counts, summed over the folds.
struct StageCounts {
  size_t background = 0, background_discarded = 0;
  size_t objects = 0, objects_discarded = 0;  // scored frames (sift, vt and unrecognized labels)
  size_t sift = 0, sift_as_sift = 0;          // stage 2 on SIFT-labelled frames
  size_t vt = 0, vt_as_sift = 0;              // stage 2 on VT-labelled frames
  void Add(const StageCounts& other);
  double BackCorrect() const;    // % background discarded
  double BackIncorrect() const;  // % object frames discarded
  double LoweCorrect() const;    // % SIFT frames sent to SIFT
  double LoweIncorrect() const;  // % VT frames sent to SIFT
  double VtCorrect() const;      // % VT frames sent to VT
  // Mean of the per-class correct shares of both stages (balanced accuracy; what tuning maximizes).
  double BalancedAccuracy() const;
};

struct EndToEnd {
  size_t frames = 0, discarded = 0, sift = 0, vt = 0;
  size_t true_positives = 0, false_positives = 0, false_negatives = 0;
  double cpu_ms = 0;         // total: the policy's own cost plus the recognizers it ran
  double policy_cpu_ms = 0;  // the policy's own part
  void Add(const EndToEnd& other);
  double Recall() const;
  double Precision() const;
  double FMeasure() const;
};

struct FoldResult {
  StageCounts stages;
  EndToEnd end_to_end;
};

// Runs `policy` on `test` frames.
FoldResult Apply(const FramePolicy& policy, const std::vector<LabelledFrame>& test);

// Leave-one-out over the sequences present in `frames`: for each sequence, train on the others,
// test on it. `make` trains a policy; summed results. `per_sequence` (optional) gets each fold.
FoldResult LeaveOneOut(const std::vector<LabelledFrame>& frames,
                       const std::function<FramePolicy(const std::vector<LabelledFrame>&)>& make,
                       std::vector<std::pair<std::string, FoldResult>>* per_sequence = nullptr);

// The names of the sequences in `frames`, in first-seen order.
std::vector<std::string> SequenceNames(const std::vector<LabelledFrame>& frames);
std::vector<LabelledFrame> FramesOf(const std::vector<LabelledFrame>& frames,
                                    const std::vector<std::string>& names);

}  // namespace robotd::tools
