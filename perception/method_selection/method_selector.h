#pragma once
// The method selector of thesis ch. 7 (Fig. 7.1): a two-stage decision per frame (or window) from
// cheap image attributes. Stage 1 decides whether the frame is worth analysing or is background to
// discard; stage 2 whether Lowe's SIFT recognizer (ch. 5) or the vocabulary tree (ch. 6) should
// run on it. Each stage is a Q-learning classifier (q_classifier.h) over the discretized
// attributes of one of the thesis' three sets (7.4): MS (mean, standard deviation of the grey
// levels), MSE (+ histogram entropy) or DoG (+ the number of DoG interest points), computed on the
// full image or on its 10 x 10 reduction. The DoG count is always taken on the full image (a
// 10 x 10 image has no DoG points); the grid axis of the count is log(1 + count).
//
// The table is stored (Write / Read) with the attribute set, the image, the discretization and
// both stages' Q values, in the core container (core/binary_format.h, magic RBDSELQT).
#include <cstdint>
#include <filesystem>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "perception/features/image_attributes.h"
#include "perception/method_selection/q_classifier.h"

namespace robotd::perception {

enum class AttributeSet { kMeanStd, kMeanStdEntropy, kMeanStdDog };  // thesis 7.4: MS, MSE, DoG
enum class AttributeImage { kFull, kReduced };                       // thesis 7.4: full, 10 x 10
enum class SelectorDecision { kDiscard, kSift, kVocabularyTree };
// What a training frame is (the tool labels frames by running both recognizers): background
// (nothing the recognizers should find), best recognized by SIFT or by the vocabulary tree, or an
// object frame that neither recognized (stage 1 "analyse", no stage-2 reward).
enum class FrameLabel { kBackground, kSift, kVocabularyTree, kUnrecognized };

const char* AttributeSetName(AttributeSet set);        // "MS", "MSE", "DoG"
const char* AttributeImageName(AttributeImage image);  // "full", "10x10"
const char* DecisionName(SelectorDecision decision);   // "discard", "sift", "vt"
const char* FrameLabelName(FrameLabel label);          // "background", "sift", "vt", "unrecognized"
std::optional<AttributeSet> ParseAttributeSet(std::string_view name);
std::optional<AttributeImage> ParseAttributeImage(std::string_view name);
const std::vector<AttributeSet>& AllAttributeSets();

// The attribute vector of a set: (mean, std[, entropy | log(1 + DoG count)]).
std::vector<double> SelectorAttributes(const ImageAttributes& attributes, AttributeSet set,
                                       AttributeImage image);

// The attribute computation a set needs: the 10 x 10 (reduced_side_px) statistics always, the DoG
// count (at the frame's own resolution, first_octave_scale 1) only for the DoG set.
ImageAttributeOptions SelectorAttributeOptions(AttributeSet set, int reduced_side_px = 10);

// One axis of the discretization: `bins` equal cells over [low, high]; values outside go to the
// end cells.
struct AttributeAxis {
  double low = 0, high = 1;
  int bins = 16;
  int BinOf(double value) const;
};

struct MethodSelectorOptions {
  AttributeSet attributes = AttributeSet::kMeanStdEntropy;  // thesis Tables 7.1 / 7.2: MSE is best
  AttributeImage image = AttributeImage::kReduced;          // thesis: 10 x 10 as good as full for MSE
  // Cells per attribute axis (ours; the thesis' 256 x 100 grid held 520 images, ours hold a few
  // hundred frames). The tuning run of docs/method_selector.md preferred 6 by a margin within its
  // noise (65.3% balanced accuracy against 64.2-64.7% for 8-16); the daemon's table there uses 6.
  int bins = 12;
  // Each axis spans the training samples' range widened by this share of it on both sides (ours).
  double range_margin = 0.05;
  int reduced_side_px = 10;  // side of the reduced image; thesis 7.4
  // Stage 1: weight of the object frames' rewards against the background's. Discarding an object
  // frame loses its objects, analysing a background frame only costs time, so > 1 discards less
  // (ours; 1 = the thesis' symmetric +-10; tuned in docs/method_selector.md).
  double analyse_weight = 1;
  QLearningOptions learning;

  void Check() const;  // throws std::invalid_argument naming the field
};

struct SelectorSample {
  ImageAttributes attributes;
  FrameLabel label = FrameLabel::kBackground;
};

struct SelectorTrainingReport {
  QTrainingReport discard_stage, method_stage;
  size_t background = 0, sift = 0, vocabulary_tree = 0, unrecognized = 0;  // training samples
};

class MethodSelector {
 public:
  // Throws std::invalid_argument for bad options or an empty sample set.
  static MethodSelector Train(const std::vector<SelectorSample>& samples,
                              const MethodSelectorOptions& options, SelectorTrainingReport* report = nullptr);

  // Stage 1, then stage 2.
  SelectorDecision Select(const ImageAttributes& attributes) const;
  bool Analyse(const ImageAttributes& attributes) const;             // stage 1
  SelectorDecision Method(const ImageAttributes& attributes) const;  // stage 2: kSift or kVocabularyTree
  // Computes the attributes the table needs from an 8-bit grey or BGR frame and decides.
  SelectorDecision Select(const cv::Mat& frame) const;
  // The attribute computation Select(frame) runs (the DoG count only for the DoG set).
  ImageAttributeOptions attribute_options() const;

  AttributeSet attributes() const { return attributes_; }
  AttributeImage image() const { return image_; }
  const std::vector<AttributeAxis>& axes() const { return axes_; }
  const QClassifier& discard_stage() const { return discard_stage_; }
  const QClassifier& method_stage() const { return method_stage_; }
  int CellOf(const ImageAttributes& attributes) const;
  // "MSE 10x10, 12 x 12 x 12 cells".
  std::string Describe() const;

  // Atomic write; Read throws FileError naming the file and what is wrong with it (truncated,
  // corrupt, another kind or version, values out of range).
  void Write(const std::filesystem::path& path) const;
  static MethodSelector Read(const std::filesystem::path& path);

 private:
  AttributeSet attributes_ = AttributeSet::kMeanStdEntropy;
  AttributeImage image_ = AttributeImage::kReduced;
  int reduced_side_px_ = 10;
  std::vector<AttributeAxis> axes_;
  QClassifier discard_stage_;  // class 0 discard, 1 analyse
  QClassifier method_stage_;   // class 0 SIFT, 1 vocabulary tree
};

}  // namespace robotd::perception
