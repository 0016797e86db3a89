#pragma once
// Object detection in unsegmented frames with a vocabulary tree (thesis ch. 6): windows come
// from a sliding grid (with per-word integral images, eq. 6.6) or from floodcanny regions; each
// window with enough features is classified by k-NN over the database, optionally filtered by
// the ratio test of eq. 6.7, and reported as a Detection. Overlapping detections of one object
// are all reported; SuppressNonMaxima (non_maxima_suppression.h) reduces them to one.
#include <memory>
#include <opencv2/core.hpp>
#include <span>
#include <string>
#include <vector>

#include "perception/detection.h"
#include "perception/features/feature.h"
#include "perception/vocabulary_tree/floodcanny.h"
#include "perception/vocabulary_tree/frame_words.h"
#include "perception/vocabulary_tree/nearest_neighbor_classifier.h"
#include "perception/vocabulary_tree/sliding_windows.h"
#include "perception/vocabulary_tree/vocabulary_database.h"

namespace robotd::perception {

enum class WindowSource {
  kSlidingWindows,  // every grid window (thousands per frame)
  kFloodCanny,      // five windows per floodcanny region; thesis 6.2.1 selected this
};

struct VocabularyTreeDetectorOptions {
  WindowSource windows = WindowSource::kFloodCanny;
  SlidingWindowOptions sliding;
  FloodCannyOptions floodcanny;
  bool use_integral_images = true;   // eq. 6.6 for sliding windows; false = direct counting
  int min_features_per_window = 10;  // windows with fewer features are skipped (thesis Fig. 6.6.a varies it)
  NearestNeighborOptions knn;        // k = 5: thesis' best recall / false-positive balance
  bool use_ratio_filter = true;      // eq. 6.7
  double ratio_delta = 0.8;          // eq. 6.7 delta; thesis: 0.8 (-500 FP/image, -5% recall)
  // Documents of this class model clutter; windows it wins are not reported (thesis 6.2 suggests
  // background samples to fight false positives). Empty = every class is an object.
  std::string background_label = "background";

  void Check() const;  // throws std::invalid_argument naming the field
};

// What happened to the windows of one frame.
struct DetectionStatistics {
  size_t windows = 0;            // proposed
  size_t windows_evaluated = 0;  // with enough features, classified
  size_t rejected_by_ratio = 0;  // eq. 6.7
  size_t background = 0;         // won by the background class
  size_t reported = 0;
};

class VocabularyTreeDetector {
 public:
  // Throws std::invalid_argument for an unbuilt database or a bad option (named).
  VocabularyTreeDetector(std::shared_ptr<const VocabularyDatabase> database,
                         VocabularyTreeDetectorOptions options = {});

  // `image` (8-bit grey or BGR) gives the frame size and, for floodcanny, the pixels;
  // positions[i] is the location of descriptor row i.
  std::vector<Detection> Detect(const cv::Mat& image, std::span<const cv::Point2f> positions,
                                const cv::Mat& descriptors, uint64_t frame_sequence = 0,
                                DetectionStatistics* statistics = nullptr) const;
  std::vector<Detection> Detect(const cv::Mat& image, const FeatureSet& features, uint64_t frame_sequence = 0,
                                DetectionStatistics* statistics = nullptr) const;
  // The steps of Detect one by one (so callers can time them): `frame` from QuantizeFrame over
  // this detector's database, `windows` from ProposeWindows of a frame of `frame_size`. With
  // sliding windows and integral images, windows off the grid are counted directly.
  std::vector<Detection> DetectInWindows(cv::Size frame_size, const FrameWords& frame,
                                         std::span<const cv::Rect> windows, uint64_t frame_sequence = 0,
                                         DetectionStatistics* statistics = nullptr) const;

  // The windows the configured source proposes for a frame.
  std::vector<cv::Rect> ProposeWindows(const cv::Mat& image) const;
  // Classifies one window's word histogram; nullopt-like result (has_class false) when empty.
  NearestNeighborClassification ClassifyHistogram(const WordHistogram& histogram) const;

  const VocabularyTreeDetectorOptions& options() const { return options_; }
  const VocabularyDatabase& database() const { return *database_; }

 private:
  std::shared_ptr<const VocabularyDatabase> database_;
  VocabularyTreeDetectorOptions options_;
  int background_class_ = -1;
};

}  // namespace robotd::perception
