#include "perception/vocabulary_tree/vocabulary_recognizer_training.h"

#include <algorithm>
#include <chrono>
#include <opencv2/imgproc.hpp>
#include <random>
#include <set>
#include <stdexcept>

#include "core/clock.h"
#include "core/options_check.h"
#include "perception/features/detect_features.h"
#include "perception/vocabulary_tree/descriptor_encoding.h"

namespace robotd::perception {

namespace vocabulary_recognizer_training_cc {

bool Inside(const cv::Point2f& p, const cv::Rect2d& box) {
  return p.x >= box.x && p.x < box.x + box.width && p.y >= box.y && p.y < box.y + box.height;
}

// Rows of `descriptors` (CV_8U) at `rows`.
cv::Mat SelectRows(const cv::Mat& descriptors, const std::vector<int>& rows) {
  cv::Mat selected(static_cast<int>(rows.size()), descriptors.cols, descriptors.type());
  for (size_t i = 0; i < rows.size(); ++i) descriptors.row(rows[i]).copyTo(selected.row(static_cast<int>(i)));
  return selected;
}

}  // namespace vocabulary_recognizer_training_cc

using namespace vocabulary_recognizer_training_cc;

void VocabularyRecognizerTrainingOptions::Check() const {
  const OptionsCheck check("VocabularyRecognizerTrainingOptions");
  const std::string detectors_problem = DetectorCombinationProblem(detectors);
  check.That(detectors_problem.empty(), "detectors", detectors_problem)
      .That(!model_sides_px.empty(), "model_sides_px", "must not be empty");
  for (int side : model_sides_px) check.AtLeast("model_sides_px", side, 16);
  check.That(!model_squeezes.empty(), "model_squeezes", "must not be empty");
  for (double squeeze : model_squeezes) {
    check.That(squeeze > 0 && squeeze <= 1, "model_squeezes",
               "entries must be in (0, 1], got " + FormatOptionNumber(squeeze));
  }
  check.AtLeast("min_features_per_document", min_features_per_document, 1)
      .AtLeast("background_windows_per_image", background_windows_per_image, 0)
      .AtLeast("background_min_side_px", background_min_side_px, 16)
      .AtLeast("background_max_side_px", background_max_side_px, background_min_side_px)
      .InRange("max_object_share", max_object_share, 0, 1)
      .AtLeast("object_padding_px", object_padding_px, 0)
      .NotEmpty("background_label", background_label);
  features.Check();
  tree.Check();
  database.Check();
}

std::vector<cv::Mat> ModelDocumentImages(const cv::Mat& image,
                                         const VocabularyRecognizerTrainingOptions& options) {
  options.Check();
  if (image.empty()) throw std::invalid_argument("ModelDocumentImages: empty image");
  const int longer = std::max(image.cols, image.rows);
  std::set<int> sides;  // a side above the image's own becomes the image's own (no upscaling)
  for (int side : options.model_sides_px) sides.insert(std::min(side, longer));
  std::vector<cv::Mat> versions;
  for (auto side = sides.rbegin(); side != sides.rend(); ++side) {
    const double scale = static_cast<double>(*side) / longer;
    for (double squeeze : options.model_squeezes) {
      const cv::Size size(std::max(1, cvRound(image.cols * scale * squeeze)),
                          std::max(1, cvRound(image.rows * scale)));
      if (size == image.size()) {
        versions.push_back(image);
        continue;
      }
      cv::Mat resized;
      cv::resize(image, resized, size, 0, 0, cv::INTER_AREA);
      versions.push_back(resized);
    }
  }
  return versions;
}

TrainedVocabularyRecognizer TrainVocabularyRecognizer(const std::vector<LabelledImage>& models,
                                                      const std::vector<BackgroundImage>& backgrounds,
                                                      const VocabularyRecognizerTrainingOptions& options,
                                                      const StopRequested& stop) {
  options.Check();
  const std::vector<DetectorKind> detectors = ParseDetectorCombination(options.detectors);
  struct Document {
    cv::Mat descriptors;  // CV_8U
    std::string label;
  };
  std::vector<Document> documents;
  std::vector<cv::Mat> training;  // the tree's descriptors, in blocks
  TrainedVocabularyRecognizer result;
  VocabularyRecognizerTrainingReport& report = result.report;

  std::chrono::steady_clock::time_point start = std::chrono::steady_clock::now();
  std::set<std::string> labels, trained;
  for (const LabelledImage& model : models) {
    if (model.label.empty()) throw std::invalid_argument("TrainVocabularyRecognizer: a model has no label");
    if (model.label == options.background_label) {
      throw std::invalid_argument("TrainVocabularyRecognizer: a model is labelled \"" +
                                  options.background_label + "\", the background label");
    }
    labels.insert(model.label);
    ThrowIfCancelled(stop, "TrainVocabularyRecognizer");
    for (const cv::Mat& version : ModelDocumentImages(model.image, options)) {
      if (std::min(version.cols, version.rows) < 16) continue;  // too small for any detector
      const FeatureSet features = DetectFeatures(version, detectors, options.features);
      if (static_cast<int>(features.size()) < options.min_features_per_document) continue;
      const cv::Mat bytes = SiftDescriptorsToBytes(features.descriptors);
      documents.push_back({bytes, model.label});
      training.push_back(bytes);
      trained.insert(model.label);
      ++report.model_documents;
    }
  }
  for (const std::string& label : labels)
    if (!trained.count(label)) report.untrained_labels.push_back(label);
  if (report.model_documents == 0)
    throw std::invalid_argument("TrainVocabularyRecognizer: no model image has enough features");

  std::mt19937_64 random(options.seed);
  for (const BackgroundImage& background : backgrounds) {
    if (background.image.empty())
      throw std::invalid_argument("TrainVocabularyRecognizer: empty background image");
    if (options.background_windows_per_image == 0) break;
    ThrowIfCancelled(stop, "TrainVocabularyRecognizer");
    std::vector<cv::Rect2d> avoid;
    for (const cv::Rect2d& box : background.objects) {
      const double pad = options.object_padding_px;
      avoid.emplace_back(box.x - pad, box.y - pad, box.width + 2 * pad, box.height + 2 * pad);
    }
    const FeatureSet features = DetectFeatures(background.image, detectors, options.features);
    if (features.empty()) continue;
    const cv::Mat bytes = SiftDescriptorsToBytes(features.descriptors);
    // Every feature outside the objects trains the tree once.
    std::vector<int> outside;
    for (size_t i = 0; i < features.size(); ++i) {
      const cv::Point2f& p = features.features[i].position;
      if (std::none_of(avoid.begin(), avoid.end(), [&](const cv::Rect2d& box) { return Inside(p, box); }))
        outside.push_back(static_cast<int>(i));
    }
    if (!outside.empty()) training.push_back(SelectRows(bytes, outside));
    const int max_side_x = std::min(options.background_max_side_px, background.image.cols);
    const int max_side_y = std::min(options.background_max_side_px, background.image.rows);
    if (max_side_x < options.background_min_side_px || max_side_y < options.background_min_side_px) continue;
    std::uniform_int_distribution<int> width(options.background_min_side_px, max_side_x);
    std::uniform_int_distribution<int> height(options.background_min_side_px, max_side_y);
    int accepted = 0;
    for (int attempt = 0; attempt < 40 * options.background_windows_per_image &&
                          accepted < options.background_windows_per_image;
         ++attempt) {
      const int w = width(random), h = height(random);
      const int x = std::uniform_int_distribution<int>(0, background.image.cols - w)(random);
      const int y = std::uniform_int_distribution<int>(0, background.image.rows - h)(random);
      const cv::Rect2d window(x, y, w, h);
      double covered = 0;
      for (const cv::Rect2d& box : avoid) covered += (window & box).area();
      if (covered > options.max_object_share * window.area()) continue;
      std::vector<int> rows;
      for (size_t i = 0; i < features.size(); ++i)
        if (Inside(features.features[i].position, window)) rows.push_back(static_cast<int>(i));
      if (static_cast<int>(rows.size()) < options.min_features_per_document) continue;
      documents.push_back({SelectRows(bytes, rows), options.background_label});
      ++report.background_documents;
      ++accepted;
    }
  }
  report.features_ms = MillisecondsSince(start);

  start = std::chrono::steady_clock::now();
  cv::Mat all;
  cv::vconcat(training, all);
  report.descriptors = static_cast<size_t>(all.rows);
  VocabularyTree trained_tree = TrainVocabularyTree(all, options.tree, [&](const TrainingProgress&) {
    ThrowIfCancelled(stop, "TrainVocabularyRecognizer");
  });
  trained_tree.set_detectors(options.detectors);
  trained_tree.set_feature_options(options.features);
  auto tree = std::make_shared<const VocabularyTree>(std::move(trained_tree));
  report.leaves = tree->leaf_count();
  report.tree_ms = MillisecondsSince(start);

  start = std::chrono::steady_clock::now();
  auto database = std::make_shared<VocabularyDatabase>(tree, options.database);
  for (const Document& document : documents) database->AddDocument(document.descriptors, document.label);
  database->Build();
  report.database_ms = MillisecondsSince(start);
  result.tree = std::move(tree);
  result.database = std::move(database);
  return result;
}

}  // namespace robotd::perception
