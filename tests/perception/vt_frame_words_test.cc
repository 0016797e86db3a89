#include <gtest/gtest.h>

#include <stdexcept>

#include "perception/vocabulary_tree/frame_words.h"

namespace robotd::perception {
namespace vt_frame_words_test {

// Root with children 1, 2; node 1 with children 3, 4. Centres: every value of node n is kValues[n].
std::shared_ptr<const VocabularyTree> SmallTree() {
  constexpr uint8_t kValues[] = {0, 10, 100, 0, 20};
  std::vector<uint8_t> centers(5 * 128);
  for (int n = 0; n < 5; ++n) std::fill_n(centers.begin() + n * 128, 128, kValues[n]);
  return std::make_shared<VocabularyTree>(
      VocabularyTree::FromNodes({2, 2}, {1, 3, 0, 0, 0}, {2, 2, 0, 0, 0}, centers));
}

TEST(FrameWords, QuantizesEveryFeatureIntoItsPathWords) {
  const VocabularyDatabase database(SmallTree());  // all-node words
  cv::Mat descriptors(3, 128, CV_8U);
  descriptors.row(0).setTo(2);   // leaf 3, path 1 3
  descriptors.row(1).setTo(18);  // leaf 4, path 1 4
  descriptors.row(2).setTo(90);  // leaf 2, path 2
  const std::vector<cv::Point2f> positions{{5, 5}, {50, 5}, {5, 50}};
  const FrameWords frame = QuantizeFrame(database, positions, descriptors);
  EXPECT_EQ(frame.size(), 3u);
  EXPECT_EQ(frame.word_offsets, (std::vector<uint32_t>{0, 2, 4, 5}));
  EXPECT_EQ(frame.words, (std::vector<uint32_t>{1, 3, 1, 4, 2}));
  EXPECT_THROW(QuantizeFrame(database, std::vector<cv::Point2f>{{1, 1}}, descriptors), std::invalid_argument);
}

TEST(FrameWords, CountsOnlyFeaturesInsideHalfOpenWindow) {
  const VocabularyDatabase database(SmallTree());
  cv::Mat descriptors(4, 128, CV_8U);
  descriptors.row(0).setTo(2);
  descriptors.row(1).setTo(2);
  descriptors.row(2).setTo(18);
  descriptors.row(3).setTo(90);
  // The window [0, 20) x [0, 20): (19.9, 0) is in, (20, 0) is out.
  const std::vector<cv::Point2f> positions{{0, 0}, {19.9f, 0}, {20, 0}, {5, 19.5f}};
  const FrameWords frame = QuantizeFrame(database, positions, descriptors);
  const cv::Rect window(0, 0, 20, 20);
  EXPECT_EQ(CountFeaturesInWindow(frame, window), 3);
  EXPECT_EQ(CountWordsInWindow(frame, window), (WordHistogram{{1, 2}, {2, 1}, {3, 2}}));
  EXPECT_TRUE(CountWordsInWindow(frame, cv::Rect(100, 100, 20, 20)).empty());
}

}  // namespace vt_frame_words_test
}  // namespace robotd::perception
