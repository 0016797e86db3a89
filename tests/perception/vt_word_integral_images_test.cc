#include <gtest/gtest.h>

#include <random>
#include <stdexcept>

#include "perception/vocabulary_tree/sliding_windows.h"
#include "perception/vocabulary_tree/word_integral_images.h"

namespace robotd::perception {
namespace {

// A frame of random features with random word lists (no tree needed for the counting itself).
FrameWords RandomFrame(cv::Size size, int features, int vocabulary, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<float> x(0, static_cast<float>(size.width));
  std::uniform_real_distribution<float> y(0, static_cast<float>(size.height));
  std::uniform_int_distribution<uint32_t> word(0, vocabulary - 1);
  FrameWords frame;
  for (int i = 0; i < features; ++i) {
    frame.positions.emplace_back(x(rng), y(rng));
    const int count = 1 + static_cast<int>(rng() % 4);
    for (int w = 0; w < count; ++w) frame.words.push_back(word(rng));
    frame.word_offsets.push_back(static_cast<uint32_t>(frame.words.size()));
  }
  return frame;
}

TEST(WordIntegralImages, EqualDirectCountingOnEveryGridWindow) {
  const cv::Size size(320, 240);
  const FrameWords frame = RandomFrame(size, 400, 60, 7);
  const WordIntegralImages integral(frame, size, 20);
  SlidingWindowOptions options;
  options.min_side_px = 40;
  options.max_side_px = 120;
  const auto windows = SlidingWindows(size, options);
  ASSERT_GT(windows.size(), 100u);
  for (const cv::Rect& window : windows) {
    ASSERT_EQ(integral.Count(window), CountWordsInWindow(frame, window)) << window;
    ASSERT_EQ(integral.FeatureCount(window), CountFeaturesInWindow(frame, window)) << window;
  }
  // The whole image holds every feature.
  EXPECT_EQ(integral.FeatureCount(cv::Rect(0, 0, 320, 240)), 400);
}

TEST(WordIntegralImages, HandlesImageNotMultipleOfCellAndFeaturesOnBorders) {
  const cv::Size size(130, 95);  // 7 x 5 cells, the last ones partial
  FrameWords frame;
  for (const cv::Point2f p : {cv::Point2f(0, 0), cv::Point2f(129.9f, 94.9f), cv::Point2f(20, 20),
                              cv::Point2f(-1, 3), cv::Point2f(200, 3)}) {
    frame.positions.push_back(p);
    frame.words.push_back(5);
    frame.word_offsets.push_back(static_cast<uint32_t>(frame.words.size()));
  }
  const WordIntegralImages integral(frame, size, 20);
  EXPECT_EQ(integral.FeatureCount(cv::Rect(0, 0, 140, 100)), 3);  // outside-image features ignored
  EXPECT_EQ(integral.Count(cv::Rect(20, 20, 20, 20)), (WordHistogram{{5, 1}}));
  EXPECT_EQ(integral.Count(cv::Rect(120, 80, 20, 20)), (WordHistogram{{5, 1}}));
  EXPECT_THROW(WordIntegralImages(frame, size, 0), std::invalid_argument);
}

}  // namespace
}  // namespace robotd::perception
