#include <gtest/gtest.h>

#include "perception/evaluation/detection_scoring.h"

namespace robotd::perception {
namespace {

Detection Found(const std::string& object, cv::Rect2d box, double score = 1) {
  Detection detection;
  detection.object = object;
  detection.box = box;
  detection.score = score;
  return detection;
}

TEST(EvaluationScoring, OverlapMeasuresOfEquations53And54) {
  const cv::Rect2d truth(0, 0, 100, 100);
  EXPECT_DOUBLE_EQ(IntersectionOverUnion(truth, truth), 1.0);
  EXPECT_DOUBLE_EQ(IntersectionOverUnion(truth, {50, 0, 100, 100}), 5000.0 / 15000.0);
  EXPECT_DOUBLE_EQ(IntersectionOverUnion(truth, {200, 0, 10, 10}), 0.0);
  EXPECT_DOUBLE_EQ(IntersectionOverUnion(truth, {0, 0, 0, 0}), 0.0);
  // A detection of the whole object around the visible part: IoU small, IoGT 1.
  const cv::Rect2d whole(0, 0, 100, 300);
  EXPECT_DOUBLE_EQ(IntersectionOverUnion(truth, whole), 1.0 / 3.0);
  EXPECT_DOUBLE_EQ(IntersectionOverGroundTruth(truth, whole), 1.0);
  EXPECT_DOUBLE_EQ(IntersectionOverGroundTruth(truth, {50, 50, 100, 100}), 0.25);
}

TEST(EvaluationScoring, OccludedInstancesUseIntersectionOverGroundTruth) {
  AnnotatedFrame frame;
  frame.objects.push_back({"book", {0, 0, 100, 100}, {.occluded = true}, false});
  frame.objects.push_back({"cup", {300, 0, 100, 100}, {}, false});
  const std::vector<Detection> detections{Found("book", {0, 0, 100, 300}), Found("cup", {300, 0, 100, 300})};
  const FrameScore score = ScoreFrame(frame, detections);
  EXPECT_EQ(score.outcomes[0], DetectionOutcome::kTruePositive);
  EXPECT_EQ(score.outcomes[1], DetectionOutcome::kFalsePositive);  // IoU 1/3 for a visible cup
  EXPECT_EQ(score.truth_found, (std::vector<bool>{true, false}));
  ScoringOptions iou_only;
  iou_only.occluded_uses_ground_truth = false;
  EXPECT_EQ(ScoreFrame(frame, detections, iou_only).outcomes[0], DetectionOutcome::kFalsePositive);
}

TEST(EvaluationScoring, WrongObjectsAndDuplicatesAreFalsePositivesStrongestFirst) {
  AnnotatedFrame frame;
  frame.objects.push_back({"book", {10, 10, 100, 100}, {}, false});
  const std::vector<Detection> detections{Found("book", {12, 12, 100, 100}, 3),
                                          Found("book", {10, 10, 100, 100}, 9),
                                          Found("poster", {10, 10, 100, 100}, 5)};
  const FrameScore score = ScoreFrame(frame, detections);
  EXPECT_EQ(score.outcomes[1], DetectionOutcome::kTruePositive);  // strongest claims the instance
  EXPECT_EQ(score.matched_truth[1], 0);
  EXPECT_DOUBLE_EQ(score.overlaps[1], 1.0);
  EXPECT_EQ(score.outcomes[0], DetectionOutcome::kFalsePositive);
  EXPECT_EQ(score.outcomes[2], DetectionOutcome::kFalsePositive);
}

TEST(EvaluationScoring, IgnoredInstancesCountNeitherWay) {
  AnnotatedFrame frame;
  frame.objects.push_back({"book", {0, 0, 20, 20}, {}, true});
  const FrameScore score = ScoreFrame(frame, {Found("book", {0, 0, 20, 20})});
  EXPECT_EQ(score.outcomes[0], DetectionOutcome::kIgnored);
  EXPECT_FALSE(score.truth_found[0]);
}

}  // namespace
}  // namespace robotd::perception
