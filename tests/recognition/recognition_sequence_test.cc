// The sequence generator (tools/make_sequence) and the evaluation harness used together with the
// SIFT recognizer: a small rendered corridor sequence with exact ground truth is recognized and
// scored end to end.
#include <gtest/gtest.h>

#include <filesystem>
#include <memory>
#include <opencv2/imgcodecs.hpp>

#include "perception/evaluation/recognition_evaluation.h"
#include "perception/sift_recognition/sift_frame_recognizer.h"
#include "support/error_of.h"
#include "support/small_sequence.h"
#include "support/temp_dir.h"
#include "tools/make_sequence/sequence_generator.h"

namespace robotd {
namespace recognition_sequence_test {

using namespace perception;

TEST(RecognitionSequence, GeneratorOptionsAreCheckedWithTheFieldNamed) {
  tools::SequenceGeneratorOptions options;
  EXPECT_NO_THROW(options.Check());
  options.blur_share = 1.5;
  EXPECT_EQ(test_support::ErrorOf<std::invalid_argument>([&] { tools::BuildSequenceWorld(options); }),
            "SequenceGeneratorOptions.blur_share: must be in [0, 1], got 1.5");
  options = {};
  options.poster_spacing_m = 0.5;  // posters would overlap
  EXPECT_EQ(test_support::ErrorOf<std::invalid_argument>([&] { tools::BuildSequenceWorld(options); }),
            "SequenceGeneratorOptions.poster_spacing_m: must exceed poster_width_m (0.9), got 0.5");
}

TEST(RecognitionSequence, GeneratorWritesFramesModelsAndGroundTruth) {
  if (!test_support::PhotosPresent()) GTEST_SKIP() << "opencv-doc photos missing";
  test_support::TempDir dir;
  const AnnotatedSequence written =
      tools::GenerateSequence(test_support::SmallCorridorSequence(12, 3), dir.path());
  const AnnotatedSequence sequence = ReadAnnotatedSequence(dir / "sequence.json");
  ASSERT_EQ(sequence.frames.size(), 12u);
  ASSERT_EQ(sequence.objects.size(), 4u);
  for (const SequenceObject& object : sequence.objects) {
    ASSERT_EQ(object.model_images.size(), 1u);
    EXPECT_FALSE(cv::imread(sequence.Resolve(object.model_images[0]).string()).empty()) << object.name;
  }
  size_t instances = 0;
  for (const AnnotatedFrame& frame : sequence.frames) {
    const cv::Mat image = cv::imread(sequence.Resolve(frame.image).string());
    ASSERT_EQ(image.size(), cv::Size(320, 240)) << frame.image;
    for (const GroundTruthObject& truth : frame.objects) {
      EXPECT_NE(truth.object.rfind("distractor", 0), 0u) << "distractors are not annotated";
      EXPECT_GE(truth.box.x, -0.5);
      EXPECT_GE(truth.box.y, -0.5);
      EXPECT_LE(truth.box.x + truth.box.width, 320.5);
      EXPECT_LE(truth.box.y + truth.box.height, 240.5);
      EXPECT_EQ(truth.conditions.blurred, frame.conditions.blurred);
      instances += !truth.ignore;
    }
  }
  EXPECT_GE(instances, 6u) << "12 frames past 4 posters";
  // The same options give the same sequence.
  test_support::TempDir again;
  const AnnotatedSequence repeated =
      tools::GenerateSequence(test_support::SmallCorridorSequence(12, 3), again.path());
  ASSERT_EQ(repeated.frames.size(), written.frames.size());
  for (size_t f = 0; f < written.frames.size(); ++f) {
    ASSERT_EQ(repeated.frames[f].objects.size(), written.frames[f].objects.size());
    for (size_t i = 0; i < written.frames[f].objects.size(); ++i)
      EXPECT_EQ(repeated.frames[f].objects[i].box, written.frames[f].objects[i].box);
  }
}

TEST(RecognitionSequence, SiftRecognizerScoresWellOnAGeneratedSequence) {
  if (!test_support::PhotosPresent()) GTEST_SKIP() << "opencv-doc photos missing";
  test_support::TempDir dir;
  const AnnotatedSequence sequence =
      tools::GenerateSequence(test_support::SmallCorridorSequence(12, 3), dir.path());
  auto database = std::make_shared<SiftObjectDatabase>("D");
  for (const SequenceObject& object : sequence.objects)
    database->AddObject(object.name,
                        {ModelImage{cv::imread(sequence.Resolve(object.model_images[0]).string()), {}, {}}});
  SiftFrameRecognizer recognizer(SiftRecognizer(database), "sift:default");
  const RecognitionEvaluation evaluation = EvaluateSequence(sequence, recognizer);
  const DetectionCounts& overall = evaluation.overall();
  SCOPED_TRACE(evaluation.FormatTables());
  EXPECT_GE(overall.true_positives + overall.false_negatives, 6u);
  EXPECT_GE(overall.Precision(), 0.8);
  EXPECT_GE(overall.Recall(), 0.4);
  ASSERT_EQ(evaluation.MeanStageMs().size(), 7u);  // features .. heuristics, homography
  EXPECT_EQ(evaluation.MeanStageMs()[0].stage, "features");
}

}  // namespace recognition_sequence_test
}  // namespace robotd
