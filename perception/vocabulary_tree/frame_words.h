#pragma once
// The features of one frame reduced to what window classification needs: where each feature is
// and which visual words it contributes. Direct counting of the words inside a window lives here;
// WordIntegralImages (eq. 6.6) computes the same counts in time independent of the features.
#include <cstdint>
#include <opencv2/core.hpp>
#include <span>
#include <vector>

#include "perception/vocabulary_tree/vocabulary_database.h"

namespace robotd::perception {

struct FrameWords {
  std::vector<cv::Point2f> positions;     // pixels
  std::vector<uint32_t> word_offsets{0};  // words of feature i: words[word_offsets[i] .. word_offsets[i+1])
  std::vector<uint32_t> words;            // node ids under the database's word set
  size_t size() const { return positions.size(); }
};

// Quantizes every descriptor (N x 128, CV_8U or CV_32F, one row per position). Throws
// std::invalid_argument when the counts differ.
FrameWords QuantizeFrame(const VocabularyDatabase& database, std::span<const cv::Point2f> positions,
                         const cv::Mat& descriptors);

// A feature at (x, y) is inside `window` when window.x <= x < window.x + window.width and
// likewise in y; the same rule as the integral images.
int CountFeaturesInWindow(const FrameWords& frame, const cv::Rect& window);
// Direct counting: visits every feature, O(features) per window.
WordHistogram CountWordsInWindow(const FrameWords& frame, const cv::Rect& window);

}  // namespace robotd::perception
