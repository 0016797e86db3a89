#include "perception/vocabulary_tree/frame_words.h"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace robotd::perception {

namespace {

bool Inside(const cv::Point2f& p, const cv::Rect& window) {
  return p.x >= window.x && p.x < window.x + window.width && p.y >= window.y &&
         p.y < window.y + window.height;
}

}  // namespace

FrameWords QuantizeFrame(const VocabularyDatabase& database, std::span<const cv::Point2f> positions,
                         const cv::Mat& descriptors) {
  if (static_cast<size_t>(descriptors.rows) != positions.size()) {
    throw std::invalid_argument("QuantizeFrame: " + std::to_string(positions.size()) + " positions but " +
                                std::to_string(descriptors.rows) + " descriptor rows");
  }
  FrameWords frame;
  frame.positions.assign(positions.begin(), positions.end());
  const std::vector<uint32_t> leaves = database.tree().QuantizeToLeaves(descriptors);
  frame.word_offsets.reserve(leaves.size() + 1);
  for (uint32_t leaf : leaves) {
    database.AppendWordsOfLeaf(leaf, frame.words);
    frame.word_offsets.push_back(static_cast<uint32_t>(frame.words.size()));
  }
  return frame;
}

int CountFeaturesInWindow(const FrameWords& frame, const cv::Rect& window) {
  return static_cast<int>(std::count_if(frame.positions.begin(), frame.positions.end(),
                                        [&](const cv::Point2f& p) { return Inside(p, window); }));
}

WordHistogram CountWordsInWindow(const FrameWords& frame, const cv::Rect& window) {
  std::vector<uint32_t> words;
  for (size_t i = 0; i < frame.size(); ++i) {
    if (!Inside(frame.positions[i], window)) continue;
    words.insert(words.end(), frame.words.begin() + frame.word_offsets[i],
                 frame.words.begin() + frame.word_offsets[i + 1]);
  }
  return HistogramOfWords(std::move(words));
}

}  // namespace robotd::perception
