#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

#include "core/atomic_file.h"
#include "perception/evaluation/recognition_evaluation.h"
#include "support/error_of.h"
#include "support/temp_dir.h"

namespace robotd::perception {
namespace evaluation_recognition_evaluation_test {

Detection Found(const std::string& object, cv::Rect2d box) {
  Detection detection;
  detection.object = object;
  detection.box = box;
  return detection;
}

AnnotatedSequence TwoObjectSequence() {
  AnnotatedSequence sequence;
  sequence.name = "hand-made";
  sequence.objects = {{"book", {"models/book.png"}, "textured"}, {"mug", {}, "untextured"}};
  AnnotatedFrame first{
      "f0.png", 0, {}, {{"book", {0, 0, 50, 50}, {}, false}, {"mug", {100, 0, 50, 50}, {}, false}}};
  AnnotatedFrame second{
      "f1.png", 1, {.blurred = true}, {{"book", {0, 0, 50, 50}, {.blurred = true, .occluded = true}, false}}};
  sequence.frames = {first, second};
  return sequence;
}

TEST(EvaluationReport, CountsPerObjectCategoryAndCondition) {
  const AnnotatedSequence sequence = TwoObjectSequence();
  RecognitionEvaluation evaluation(sequence, "test");
  // Frame 0: book found, mug missed, a false "mug" elsewhere.
  evaluation.AddFrame(sequence.frames[0], {Found("book", {1, 1, 50, 50}), Found("mug", {300, 300, 40, 40})},
                      {{"features", 10}, {"matching", 2}}, 12);
  // Frame 1 (blurred): the occluded book found by a box around the whole object (eq. 5.4).
  evaluation.AddFrame(sequence.frames[1], {Found("book", {0, 0, 50, 150})},
                      {{"features", 20}, {"matching", 4}}, 24);
  EXPECT_EQ(evaluation.frames(), 2u);
  EXPECT_EQ(evaluation.overall().true_positives, 2u);
  EXPECT_EQ(evaluation.overall().false_positives, 1u);
  EXPECT_EQ(evaluation.overall().false_negatives, 1u);
  EXPECT_DOUBLE_EQ(evaluation.overall().Recall(), 2.0 / 3.0);
  EXPECT_DOUBLE_EQ(evaluation.overall().Precision(), 2.0 / 3.0);
  EXPECT_DOUBLE_EQ(evaluation.overall().FMeasure(), 2.0 / 3.0);
  EXPECT_DOUBLE_EQ(evaluation.per_object().at("book").Recall(), 1.0);
  EXPECT_DOUBLE_EQ(evaluation.per_object().at("mug").Precision(), 0.0);
  EXPECT_EQ(evaluation.per_category().at("untextured").false_positives, 1u);
  EXPECT_EQ(evaluation.per_condition().at("normal").true_positives, 1u);
  EXPECT_EQ(evaluation.per_condition().at("normal").false_negatives, 1u);
  EXPECT_EQ(evaluation.per_condition().at("blur+occl").true_positives, 1u);
  EXPECT_DOUBLE_EQ(evaluation.MeanFrameMs(), 18.0);
  const std::vector<StageTime> stages = evaluation.MeanStageMs();
  ASSERT_EQ(stages.size(), 2u);
  EXPECT_EQ(stages[0].stage, "features");
  EXPECT_DOUBLE_EQ(stages[0].milliseconds, 15.0);
  const std::string tables = evaluation.FormatTables();
  EXPECT_NE(tables.find("| book | 2 | 2 | 0 | 1.00 | 1.00 | 1.00 |"), std::string::npos) << tables;
  EXPECT_NE(tables.find("blur+occl"), std::string::npos);
}

TEST(EvaluationReport, ConditionNamesFollowTable55) {
  EXPECT_EQ(ConditionName({}), "normal");
  EXPECT_EQ(ConditionName({.blurred = true}), "blur");
  EXPECT_EQ(ConditionName({.occluded = true}), "occluded");
  EXPECT_EQ(ConditionName({.illumination = true}), "illumination");
  EXPECT_EQ(ConditionName({.blurred = true, .occluded = true}), "blur+occl");
  EXPECT_EQ(ConditionName({.occluded = true, .illumination = true}), "occl+illum");
  EXPECT_EQ(ConditionName({.blurred = true, .illumination = true}), "blur+illum");
  EXPECT_EQ(ConditionName({true, true, true}), "blur+occl+illum");
}

TEST(EvaluationSequenceFile, RoundTripsAndNamesBadFields) {
  test_support::TempDir dir;
  const AnnotatedSequence sequence = TwoObjectSequence();
  WriteAnnotatedSequence(dir / "sequence.json", sequence);
  const AnnotatedSequence loaded = ReadAnnotatedSequence(dir / "sequence.json");
  EXPECT_EQ(loaded.name, "hand-made");
  EXPECT_EQ(loaded.base_dir, dir.path());
  ASSERT_EQ(loaded.objects.size(), 2u);
  EXPECT_EQ(loaded.objects[1].category, "untextured");
  EXPECT_EQ(loaded.objects[0].model_images, (std::vector<std::string>{"models/book.png"}));
  ASSERT_EQ(loaded.frames.size(), 2u);
  EXPECT_EQ(loaded.frames[1].conditions, (ImageConditions{.blurred = true}));
  ASSERT_EQ(loaded.frames[1].objects.size(), 1u);
  EXPECT_EQ(loaded.frames[1].objects[0].box, cv::Rect2d(0, 0, 50, 50));
  EXPECT_TRUE(loaded.frames[1].objects[0].conditions.occluded);

  WriteFileAtomically(
      dir / "bad.json",
      R"({"format_version": 1, "objects": [{"name": "a"}], "frames": [{"image": "x.png", "objects": [{"object": "b", "box": [0,0,1,1]}]}]})");
  EXPECT_THAT(test_support::ErrorOf<SequenceFormatError>([&] { ReadAnnotatedSequence(dir / "bad.json"); }),
              ::testing::HasSubstr("frames[0].objects[0]"));
  WriteFileAtomically(dir / "version.json", R"({"format_version": 9, "objects": [], "frames": []})");
  EXPECT_THROW(ReadAnnotatedSequence(dir / "version.json"), SequenceFormatError);
}

// A recognizer that reports the ground truth of a known frame size, to test EvaluateSequence.
class EchoRecognizer : public FrameRecognizer {
 public:
  std::string Name() const override { return "echo"; }
  std::vector<Detection> Recognize(const cv::Mat& frame, uint64_t, std::vector<StageTime>& stages) override {
    stages.push_back({"all", 1});
    return {Found("book", {0, 0, 50, 50}), Found("mug", {0, 0, double(frame.cols), double(frame.rows)})};
  }
};

TEST(EvaluationSequenceFile, EvaluateSequenceReadsFramesAndRunsTheRecognizer) {
  test_support::TempDir dir;
  AnnotatedSequence sequence = TwoObjectSequence();
  sequence.base_dir = dir.path();
  cv::imwrite((dir / "f0.png").string(), cv::Mat(60, 80, CV_8UC3, cv::Scalar::all(90)));
  cv::imwrite((dir / "f1.png").string(), cv::Mat(60, 80, CV_8UC3, cv::Scalar::all(90)));
  EchoRecognizer recognizer;
  int seen = 0;
  const RecognitionEvaluation evaluation =
      EvaluateSequence(sequence, recognizer, {},
                       [&](const AnnotatedFrame&, const std::vector<Detection>& d, const FrameScore&) {
                         EXPECT_EQ(d.size(), 2u);
                         ++seen;
                       });
  EXPECT_EQ(seen, 2);
  EXPECT_EQ(evaluation.per_object().at("book").true_positives, 2u);
  EXPECT_EQ(evaluation.per_object().at("mug").false_positives, 2u);
  sequence.frames[0].image = "missing.png";
  EXPECT_THROW(EvaluateSequence(sequence, recognizer), SequenceFormatError);
}

}  // namespace evaluation_recognition_evaluation_test
}  // namespace robotd::perception
