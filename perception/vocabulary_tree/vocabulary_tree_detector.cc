#include "perception/vocabulary_tree/vocabulary_tree_detector.h"

#include <cmath>
#include <optional>
#include <stdexcept>
#include <string>

#include "core/options_check.h"
#include "perception/vocabulary_tree/word_integral_images.h"

namespace robotd::perception {

void VocabularyTreeDetectorOptions::Check() const {
  OptionsCheck("VocabularyTreeDetectorOptions")
      .That(windows == WindowSource::kSlidingWindows || windows == WindowSource::kFloodCanny, "windows",
            "must be kSlidingWindows or kFloodCanny, got " + std::to_string(static_cast<int>(windows)))
      .AtLeast("min_features_per_window", min_features_per_window, 1)
      .InRange("ratio_delta", ratio_delta, 0, 1);
  sliding.Check();
  floodcanny.Check();
  knn.Check();
}

VocabularyTreeDetector::VocabularyTreeDetector(std::shared_ptr<const VocabularyDatabase> database,
                                               VocabularyTreeDetectorOptions options)
    : database_(std::move(database)), options_(std::move(options)) {
  if (database_ == nullptr || !database_->built()) {
    throw std::invalid_argument("VocabularyTreeDetector: the database must exist and be built");
  }
  options_.Check();
  const auto& classes = database_->classes();
  for (size_t c = 0; c < classes.size(); ++c) {
    if (!options_.background_label.empty() && classes[c] == options_.background_label)
      background_class_ = static_cast<int>(c);
  }
}

std::vector<cv::Rect> VocabularyTreeDetector::ProposeWindows(const cv::Mat& image) const {
  if (options_.windows == WindowSource::kSlidingWindows)
    return SlidingWindows(image.size(), options_.sliding);
  return FloodCannyWindows(SegmentFloodCanny(image, options_.floodcanny), image.size(), options_.floodcanny);
}

NearestNeighborClassification VocabularyTreeDetector::ClassifyHistogram(
    const WordHistogram& histogram) const {
  const auto ranked = database_->Query(histogram, static_cast<size_t>(options_.knn.neighbors));
  return ClassifyNearestNeighbors(ranked, *database_, options_.knn);
}

std::vector<Detection> VocabularyTreeDetector::Detect(const cv::Mat& image,
                                                      std::span<const cv::Point2f> positions,
                                                      const cv::Mat& descriptors, uint64_t frame_sequence,
                                                      DetectionStatistics* statistics) const {
  if (image.empty()) throw std::invalid_argument("VocabularyTreeDetector::Detect: empty image");
  const FrameWords frame = QuantizeFrame(*database_, positions, descriptors);
  const std::vector<cv::Rect> windows = ProposeWindows(image);
  return DetectInWindows(image.size(), frame, windows, frame_sequence, statistics);
}

std::vector<Detection> VocabularyTreeDetector::DetectInWindows(cv::Size frame_size, const FrameWords& frame,
                                                               std::span<const cv::Rect> windows,
                                                               uint64_t frame_sequence,
                                                               DetectionStatistics* statistics) const {
  DetectionStatistics local;
  DetectionStatistics& stats = statistics != nullptr ? *statistics : local;
  stats = {};
  stats.windows = windows.size();
  // Integral images need grid-aligned windows: only the sliding grid has them.
  std::optional<WordIntegralImages> integral;
  const int step = options_.sliding.step_px;
  if (options_.windows == WindowSource::kSlidingWindows && options_.use_integral_images) {
    integral.emplace(frame, frame_size, step);
  }
  // The integral images' grid covers the frame in whole cells.
  const int grid_right = (frame_size.width + step - 1) / step * step;
  const int grid_bottom = (frame_size.height + step - 1) / step * step;
  const auto on_grid = [&](const cv::Rect& w) {
    return w.x >= 0 && w.y >= 0 && w.x % step == 0 && w.y % step == 0 && w.width % step == 0 &&
           w.height % step == 0 && w.x + w.width <= grid_right && w.y + w.height <= grid_bottom;
  };
  // Largest possible distance of eq. 6.3 for non-negative unit vectors: 2 (L1), sqrt 2 (L2).
  const double max_distance = database_->options().norm == SignatureNorm::kL1 ? 2.0 : std::sqrt(2.0);

  std::vector<Detection> detections;
  for (const cv::Rect& window : windows) {
    const bool use_integral = integral && on_grid(window);
    const int features = use_integral ? integral->FeatureCount(window) : CountFeaturesInWindow(frame, window);
    if (features < options_.min_features_per_window) continue;
    ++stats.windows_evaluated;
    const WordHistogram histogram =
        use_integral ? integral->Count(window) : CountWordsInWindow(frame, window);
    const NearestNeighborClassification classification = ClassifyHistogram(histogram);
    if (!classification.has_class) continue;
    if (options_.use_ratio_filter && !PassesRatioFilter(classification, options_.ratio_delta)) {
      ++stats.rejected_by_ratio;
      continue;
    }
    if (static_cast<int>(classification.class_index) == background_class_) {
      ++stats.background;
      continue;
    }
    Detection detection;
    detection.object = database_->classes()[classification.class_index];
    detection.box = cv::Rect2d(window);
    detection.inliers = features;
    detection.score = 1.0 - classification.nearest_distance / max_distance;
    detection.method = RecognitionMethod::kVocabularyTree;
    detection.frame_sequence = frame_sequence;
    detections.push_back(std::move(detection));
  }
  stats.reported = detections.size();
  return detections;
}

std::vector<Detection> VocabularyTreeDetector::Detect(const cv::Mat& image, const FeatureSet& features,
                                                      uint64_t frame_sequence,
                                                      DetectionStatistics* statistics) const {
  std::vector<cv::Point2f> positions;
  positions.reserve(features.size());
  for (const Feature& feature : features.features) positions.push_back(feature.position);
  return Detect(image, positions, features.descriptors, frame_sequence, statistics);
}

}  // namespace robotd::perception
