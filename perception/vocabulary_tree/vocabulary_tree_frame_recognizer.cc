#include "perception/vocabulary_tree/vocabulary_tree_frame_recognizer.h"

#include <chrono>
#include <stdexcept>

#include "core/clock.h"
#include "core/options_check.h"
#include "perception/features/detect_features.h"
#include "perception/features/feature_options_file.h"
#include "perception/vocabulary_tree/descriptor_encoding.h"
#include "perception/vocabulary_tree/non_maxima_suppression.h"

namespace robotd::perception {

void VocabularyTreeRecognizerOptions::Check() const {
  const OptionsCheck check("VocabularyTreeRecognizerOptions");
  const std::string detectors_problem = DetectorCombinationProblem(detectors);
  check.That(detectors_problem.empty(), "detectors", detectors_problem)
      .InRange("nms_max_overlap", nms_max_overlap, 0, 1);
  if (features) features->Check();
  detector.Check();
}

VocabularyTreeFrameRecognizer::VocabularyTreeFrameRecognizer(
    std::shared_ptr<const VocabularyDatabase> database, VocabularyTreeRecognizerOptions options,
    std::string name)
    : options_(std::move(options)),
      detector_kinds_(ParseDetectorCombination(options_.detectors)),
      detector_(std::move(database), options_.detector),
      name_(std::move(name)) {
  options_.Check();
  // A tree quantizes the descriptors of the detectors it was trained on; others would be scored
  // silently and wrongly (issue 15), so a recorded combination must match.
  const std::string& trained_on = detector_.database().tree().detectors();
  const std::string describing = FormatDetectorCombination(detector_kinds_);
  if (!trained_on.empty() && trained_on != describing) {
    throw std::invalid_argument(
        "VocabularyTreeFrameRecognizer: the vocabulary tree was trained on detectors \"" + trained_on +
        "\", but frames would be described with \"" + describing + "\"");
  }
  const std::optional<FeatureOptions>& recorded = detector_.database().tree().feature_options();
  if (!options_.features) {
    options_.features = recorded.value_or(FeatureOptions{});
  } else if (recorded) {
    const std::string difference = FeatureOptionsDifference(*options_.features, *recorded);
    if (!difference.empty()) {
      throw std::invalid_argument(
          "VocabularyTreeFrameRecognizer: frames would be described with other feature options than the "
          "vocabulary tree was trained on (" +
          difference + ", given against recorded)");
    }
  }
}

std::vector<Detection> VocabularyTreeFrameRecognizer::Recognize(const cv::Mat& frame, uint64_t frame_sequence,
                                                                std::vector<StageTime>& stages) {
  const std::chrono::steady_clock::time_point start = std::chrono::steady_clock::now();
  const FeatureSet features = DetectFeatures(frame, detector_kinds_, *options_.features);
  const double features_ms = MillisecondsSince(start);
  std::vector<StageTime> rest;
  std::vector<Detection> detections = RecognizeFeatures(frame, features, frame_sequence, rest);
  rest.front().milliseconds = features_ms;
  stages.insert(stages.end(), rest.begin(), rest.end());
  return detections;
}

std::vector<Detection> VocabularyTreeFrameRecognizer::RecognizeFeatures(const cv::Mat& frame,
                                                                        const FeatureSet& features,
                                                                        uint64_t frame_sequence,
                                                                        std::vector<StageTime>& stages) {
  if (frame.empty()) throw std::invalid_argument("VocabularyTreeFrameRecognizer: empty frame");
  last_feature_count_ = features.size();
  std::chrono::steady_clock::time_point stage = std::chrono::steady_clock::now();
  std::vector<cv::Point2f> positions;
  positions.reserve(features.size());
  for (const Feature& feature : features.features) positions.push_back(feature.position);
  // Trees are trained on Lowe's byte encoding (vocabulary_tree_training, train_vocabulary).
  const FrameWords words =
      QuantizeFrame(detector_.database(), positions, SiftDescriptorsToBytes(features.descriptors));
  const double words_ms = MillisecondsSince(stage);

  stage = std::chrono::steady_clock::now();
  last_windows_ = detector_.ProposeWindows(frame);
  const double windows_ms = MillisecondsSince(stage);

  stage = std::chrono::steady_clock::now();
  std::vector<Detection> detections =
      detector_.DetectInWindows(frame.size(), words, last_windows_, frame_sequence, &last_statistics_);
  const double classification_ms = MillisecondsSince(stage);

  stage = std::chrono::steady_clock::now();
  if (options_.non_maxima_suppression)
    detections = SuppressNonMaxima(std::move(detections), options_.nms_max_overlap);
  const double nms_ms = options_.non_maxima_suppression ? MillisecondsSince(stage) : 0.0;

  stages.push_back({"features", 0.0});
  stages.push_back({"words", words_ms});
  stages.push_back({"windows", windows_ms});
  stages.push_back({"classification", classification_ms});
  stages.push_back({"nms", nms_ms});
  return detections;
}

}  // namespace robotd::perception
