#include <gtest/gtest.h>

#include "perception/vocabulary_tree/non_maxima_suppression.h"

namespace robotd::perception {
namespace {

Detection Make(const std::string& object, cv::Rect2d box, double score) {
  Detection d;
  d.object = object;
  d.box = box;
  d.score = score;
  d.method = RecognitionMethod::kVocabularyTree;
  return d;
}

TEST(NonMaximaSuppression, OverlapIsIntersectionOverUnion) {
  EXPECT_DOUBLE_EQ(BoxOverlap({0, 0, 10, 10}, {0, 0, 10, 10}), 1.0);
  EXPECT_DOUBLE_EQ(BoxOverlap({0, 0, 10, 10}, {5, 0, 10, 10}), 50.0 / 150.0);
  EXPECT_DOUBLE_EQ(BoxOverlap({0, 0, 10, 10}, {20, 20, 5, 5}), 0.0);
  EXPECT_DOUBLE_EQ(BoxOverlap({0, 0, 0, 0}, {0, 0, 0, 0}), 0.0);
}

TEST(NonMaximaSuppression, KeepsBestOfOverlappingSameObjectOnly) {
  std::vector<Detection> detections{
      Make("book", {0, 0, 100, 100}, 0.5),   Make("book", {10, 0, 100, 100}, 0.9),  // overlap 0.82
      Make("book", {300, 0, 100, 100}, 0.4),                                        // far away: kept
      Make("mug", {5, 5, 100, 100}, 0.3),                                           // other object: kept
      Make("book", {60, 0, 100, 100}, 0.6),  // overlap with the 0.9 one: 50/150 = 0.33 -> kept
  };
  const auto kept = SuppressNonMaxima(detections, 0.5);
  ASSERT_EQ(kept.size(), 4u);
  EXPECT_DOUBLE_EQ(kept[0].score, 0.9);
  EXPECT_DOUBLE_EQ(kept[1].score, 0.6);
  EXPECT_DOUBLE_EQ(kept[2].score, 0.4);
  EXPECT_EQ(kept[3].object, "mug");
  // A strict threshold suppresses the 0.33 overlap too.
  EXPECT_EQ(SuppressNonMaxima(detections, 0.3).size(), 3u);
}

}  // namespace
}  // namespace robotd::perception
