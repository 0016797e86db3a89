#pragma once
// The vocabulary-tree detector as a FrameRecognizer for the evaluation harness (thesis ch. 6 in
// the harness of ch. 5): features of the frame with the detector combination the tree was trained
// with, encoded as bytes (SiftDescriptorsToBytes, as the training side does), quantized once,
// windows proposed (floodcanny or the sliding grid), each window classified (VocabularyTreeDetector)
// and optionally reduced by non-maxima suppression. Stages, in this order every frame:
// "features", "words", "windows" (proposals), "classification" (integral images, histograms,
// k-NN, delta filter), "nms" (0 when off).
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "perception/features/feature_options.h"
#include "perception/frame_recognizer.h"
#include "perception/vocabulary_tree/vocabulary_tree_detector.h"

namespace robotd::perception {

struct VocabularyTreeRecognizerOptions {
  std::string detectors = "D";  // DetectFeatures combination; must be the one the tree was trained on
  // How frames are described; nullopt takes the options the tree records (the library defaults
  // for a tree that records none). Given, they must equal the recorded ones.
  std::optional<FeatureOptions> features;
  VocabularyTreeDetectorOptions detector;
  bool non_maxima_suppression = true;  // SuppressNonMaxima over the detector's output
  double nms_max_overlap = 0.5;        // IoU above which a weaker detection of the same object goes

  void Check() const;  // throws std::invalid_argument naming the field
};

class VocabularyTreeFrameRecognizer : public FrameRecognizer {
 public:
  // Throws std::invalid_argument for a null or unbuilt database, an unknown detector combination,
  // one that differs from the combination the tree records (VocabularyTree::detectors()), feature
  // options that differ from the recorded ones (VocabularyTree::feature_options(), the first
  // differing field named) or a bad option (the message names it).
  VocabularyTreeFrameRecognizer(std::shared_ptr<const VocabularyDatabase> database,
                                VocabularyTreeRecognizerOptions options = {}, std::string name = "vt");

  std::string Name() const override { return name_; }
  std::vector<Detection> Recognize(const cv::Mat& frame, uint64_t frame_sequence,
                                   std::vector<StageTime>& stages) override;
  // The same on features extracted elsewhere (positions and descriptors of `features`); the
  // "features" stage is reported as 0.
  std::vector<Detection> RecognizeFeatures(const cv::Mat& frame, const FeatureSet& features,
                                           uint64_t frame_sequence, std::vector<StageTime>& stages);

  // Of the last Recognize call: the proposed windows and what happened to them.
  const std::vector<cv::Rect>& last_windows() const { return last_windows_; }
  const DetectionStatistics& last_statistics() const { return last_statistics_; }
  size_t last_feature_count() const { return last_feature_count_; }

  const VocabularyTreeRecognizerOptions& options() const { return options_; }
  const VocabularyTreeDetector& detector() const { return detector_; }

 private:
  VocabularyTreeRecognizerOptions options_;
  std::vector<DetectorKind> detector_kinds_;
  VocabularyTreeDetector detector_;
  std::string name_;
  std::vector<cv::Rect> last_windows_;
  DetectionStatistics last_statistics_;
  size_t last_feature_count_ = 0;
};

}  // namespace robotd::perception
