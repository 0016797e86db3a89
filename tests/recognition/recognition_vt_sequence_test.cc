// The vocabulary-tree recognizer (thesis ch. 6) end to end on generated sequences: a tree and
// database are trained from one sequence's model images plus background windows of a second
// sequence rendered with another seed, then the first sequence is recognized and scored by the
// harness of the SIFT issue. A control with the model labels rotated must do much worse, so the
// thresholds cannot be met by windows that merely land on posters.
#include <gtest/gtest.h>

#include <filesystem>
#include <memory>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgcodecs.hpp>

#include "perception/evaluation/recognition_evaluation.h"
#include "perception/vocabulary_tree/vocabulary_recognizer_training.h"
#include "perception/vocabulary_tree/vocabulary_tree_frame_recognizer.h"
#include "support/small_sequence.h"
#include "support/temp_dir.h"
#include "tools/make_sequence/sequence_generator.h"

namespace robotd {
namespace recognition_vt_sequence_test {

using namespace perception;

struct Trained {
  TrainedVocabularyRecognizer recognizer;
  size_t background_frames = 0;
};

// Models from `sequence`, background windows from every frame of `background` (its object boxes
// kept out). `rotate_labels` shifts each model's label to the next object: the control.
Trained Train(const AnnotatedSequence& sequence, const AnnotatedSequence& background, bool rotate_labels) {
  std::vector<LabelledImage> models;
  for (size_t o = 0; o < sequence.objects.size(); ++o) {
    const SequenceObject& object = sequence.objects[o];
    const std::string& label =
        rotate_labels ? sequence.objects[(o + 1) % sequence.objects.size()].name : object.name;
    models.push_back({label, cv::imread(sequence.Resolve(object.model_images[0]).string())});
  }
  std::vector<BackgroundImage> backgrounds;
  for (const AnnotatedFrame& frame : background.frames) {
    BackgroundImage image{cv::imread(background.Resolve(frame.image).string()), {}};
    for (const GroundTruthObject& truth : frame.objects) image.objects.push_back(truth.box);
    backgrounds.push_back(std::move(image));
  }
  VocabularyRecognizerTrainingOptions options;
  options.tree.shape = {8, 3};
  options.tree.num_threads = 1;
  options.model_sides_px = {240, 160, 110, 75};  // the 640 px defaults halved, as the frames are
  options.background_min_side_px = 50;
  options.background_max_side_px = 150;
  return {TrainVocabularyRecognizer(models, backgrounds, options), backgrounds.size()};
}

VocabularyTreeRecognizerOptions Recognition(WindowSource windows) {
  VocabularyTreeRecognizerOptions options;
  options.detector.windows = windows;
  options.detector.sliding = {20, 60, 160};              // thesis 140-220 at 640 px, for 320 px frames
  options.detector.floodcanny.min_region_area_px = 225;  // thesis 900 px at 640 x 480
  return options;
}

class VocabularyTreeSequence : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    if (!test_support::PhotosPresent()) return;
    test_dir_ = new test_support::TempDir();
    background_dir_ = new test_support::TempDir();
    sequence_ = new AnnotatedSequence(
        tools::GenerateSequence(test_support::SmallCorridorSequence(24, 3), test_dir_->path()));
    background_ = new AnnotatedSequence(
        tools::GenerateSequence(test_support::SmallCorridorSequence(24, 11), background_dir_->path()));
    trained_ = new Trained(Train(*sequence_, *background_, false));
  }
  static void TearDownTestSuite() {
    delete trained_;
    delete background_;
    delete sequence_;
    delete background_dir_;
    delete test_dir_;
  }
  void SetUp() override {
    if (!test_support::PhotosPresent()) GTEST_SKIP() << "opencv-doc photos missing";
  }

  static RecognitionEvaluation Evaluate(const TrainedVocabularyRecognizer& trained,
                                        const VocabularyTreeRecognizerOptions& options) {
    VocabularyTreeFrameRecognizer recognizer(trained.database, options, "vt");
    return EvaluateSequence(*sequence_, recognizer);
  }
  static double FalsePositivesPerImage(const RecognitionEvaluation& evaluation) {
    return static_cast<double>(evaluation.overall().false_positives) / evaluation.frames();
  }

  static inline test_support::TempDir* test_dir_ = nullptr;
  static inline test_support::TempDir* background_dir_ = nullptr;
  static inline AnnotatedSequence* sequence_ = nullptr;
  static inline AnnotatedSequence* background_ = nullptr;
  static inline Trained* trained_ = nullptr;
};

TEST_F(VocabularyTreeSequence, SlidingWindowsFindObjectsAndNmsRemovesMostFalsePositives) {
  const VocabularyRecognizerTrainingReport& report = trained_->recognizer.report;
  EXPECT_NE(sequence_->name, background_->name) << "two seeds";
  EXPECT_EQ(trained_->background_frames, 24u);
  EXPECT_TRUE(report.untrained_labels.empty());
  EXPECT_EQ(report.model_documents, 4u * 4u * 3u) << "4 objects x 4 sides x 3 squeezes";
  EXPECT_GE(report.background_documents, 24u);

  const RecognitionEvaluation evaluation =
      Evaluate(trained_->recognizer, Recognition(WindowSource::kSlidingWindows));
  const DetectionCounts& overall = evaluation.overall();
  SCOPED_TRACE(evaluation.FormatTables());
  EXPECT_GE(overall.true_positives + overall.false_negatives, 15u);
  EXPECT_GE(overall.Recall(), 0.6);
  // NMS at IoU 0.5 keeps windows covering parts of a poster (measured: ~70 per image here).
  EXPECT_LE(FalsePositivesPerImage(evaluation), 150.0);
  ASSERT_EQ(evaluation.MeanStageMs().size(), 5u);
  EXPECT_EQ(evaluation.MeanStageMs()[3].stage, "classification");

  // Without NMS the overlapping windows of each object are all reported: many times the false
  // positives for the same true positives (thesis Fig. 6.6: "overwhelming"; ~1200 here).
  VocabularyTreeRecognizerOptions all = Recognition(WindowSource::kSlidingWindows);
  all.non_maxima_suppression = false;
  const RecognitionEvaluation without = Evaluate(trained_->recognizer, all);
  EXPECT_GE(without.overall().true_positives, overall.true_positives);
  EXPECT_GT(FalsePositivesPerImage(without), 5 * FalsePositivesPerImage(evaluation));

  // NMS at any overlap leaves about one detection per object (measured: recall 0.87, 2.2 per
  // image).
  VocabularyTreeRecognizerOptions strict = Recognition(WindowSource::kSlidingWindows);
  strict.nms_max_overlap = 0;
  const RecognitionEvaluation one = Evaluate(trained_->recognizer, strict);
  SCOPED_TRACE(one.FormatTables());
  EXPECT_GE(one.overall().Recall(), 0.5);
  EXPECT_LE(FalsePositivesPerImage(one), 5.0);
}

TEST_F(VocabularyTreeSequence, FloodCannyFindsSomeObjectsWithFewWindows) {
  const RecognitionEvaluation evaluation =
      Evaluate(trained_->recognizer, Recognition(WindowSource::kFloodCanny));
  SCOPED_TRACE(evaluation.FormatTables());
  EXPECT_GE(evaluation.overall().Recall(), 0.2);
  EXPECT_LE(FalsePositivesPerImage(evaluation), 12.0);
}

TEST_F(VocabularyTreeSequence, RotatedLabelsFindAlmostNothing) {
  // Each model trained under the next object's name: windows on posters still fire, but with the
  // wrong names (the real labels give recall >= 0.6 above; measured 0 here).
  const Trained control = Train(*sequence_, *background_, true);
  const RecognitionEvaluation wrong =
      Evaluate(control.recognizer, Recognition(WindowSource::kSlidingWindows));
  SCOPED_TRACE(wrong.FormatTables());
  EXPECT_LE(wrong.overall().Recall(), 0.2);
  EXPECT_GT(wrong.overall().false_positives, 0u);
}

}  // namespace recognition_vt_sequence_test
}  // namespace robotd
