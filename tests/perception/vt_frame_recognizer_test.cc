// The vocabulary-tree recognizer as the harness runs it: training from model and background
// images (vocabulary_recognizer_training.h) and the FrameRecognizer adapter
// (vocabulary_tree_frame_recognizer.h) on small pasted scenes of opencv-doc photos.
#include <gtest/gtest.h>

#include <algorithm>
#include <memory>
#include <stdexcept>

#include "perception/evaluation/detection_scoring.h"
#include "perception/features/detect_features.h"
#include "perception/support/sift_recognition_scenes.h"
#include "perception/vocabulary_tree/descriptor_encoding.h"
#include "perception/vocabulary_tree/non_maxima_suppression.h"
#include "perception/vocabulary_tree/vocabulary_recognizer_training.h"
#include "perception/vocabulary_tree/vocabulary_tree_frame_recognizer.h"

namespace robotd::perception {
namespace {

using namespace test_support;  // the pasted scenes of opencv-doc photos

const cv::Size kFrame(320, 240);

VocabularyRecognizerTrainingOptions SmallTraining() {
  VocabularyRecognizerTrainingOptions options;
  options.tree.shape = {6, 3};
  options.tree.num_threads = 1;
  options.model_sides_px = {200, 140, 100};
  options.model_squeezes = {1.0, 0.7};
  options.background_windows_per_image = 10;
  options.background_min_side_px = 60;
  options.background_max_side_px = 160;
  return options;
}

VocabularyTreeRecognizerOptions SlidingOptions() {
  VocabularyTreeRecognizerOptions options;
  options.detector.windows = WindowSource::kSlidingWindows;
  options.detector.sliding = {20, 80, 160};
  return options;
}

// Three models and two clutter photos as background; trained once for the whole suite.
class VocabularyTreeFrameRecognizerTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    std::vector<LabelledImage> models;
    for (const char* name : {"graf1.png", "box.png", "starry_night.jpg"}) {
      const cv::Mat photo = ModelPhoto(name, 240);
      if (photo.empty()) return;
      models.push_back({name, photo});
    }
    std::vector<BackgroundImage> backgrounds;
    for (const char* name : {"fruits.jpg", "home.jpg"}) {
      cv::Mat frame = ClutterFrame(name, kFrame);
      if (frame.empty()) return;
      backgrounds.push_back({frame, {}});
    }
    trained_ =
        new TrainedVocabularyRecognizer(TrainVocabularyRecognizer(models, backgrounds, SmallTraining()));
  }
  static void TearDownTestSuite() {
    delete trained_;
    trained_ = nullptr;
  }
  void SetUp() override {
    if (trained_ == nullptr) GTEST_SKIP() << "opencv-doc photos missing";
  }

  // graf1 at 0.55 of its 240 px model (132 x 106 px) on a clutter photo that is not a
  // background document.
  static cv::Mat SceneWithGraffiti(cv::Rect2d* box) {
    const cv::Mat model = ModelPhoto("graf1.png", 240);
    cv::Mat frame = ClutterFrame("leuvenA.jpg", kFrame);
    const double scale = 0.55;
    const cv::Point2d at(90, 60);
    PasteAffine(frame, model, SimilarityPose(scale, 0.0, at));
    *box = cv::Rect2d(at.x, at.y, model.cols * scale, model.rows * scale);
    return frame;
  }

  // What constructing a recognizer on the suite's database with `options` throws ("" when it
  // does not).
  static std::string ConstructionError(const VocabularyTreeRecognizerOptions& options) {
    try {
      VocabularyTreeFrameRecognizer recognizer(trained_->database, options);
    } catch (const std::invalid_argument& error) {
      return error.what();
    }
    return "";
  }

  static TrainedVocabularyRecognizer* trained_;
};
TrainedVocabularyRecognizer* VocabularyTreeFrameRecognizerTest::trained_ = nullptr;

TEST_F(VocabularyTreeFrameRecognizerTest, TrainingMakesModelAndBackgroundDocuments) {
  const VocabularyRecognizerTrainingReport& report = trained_->report;
  EXPECT_TRUE(report.untrained_labels.empty());
  // 3 sides x 2 squeezes per model; all textured enough.
  EXPECT_EQ(report.model_documents, 18u);
  EXPECT_EQ(report.background_documents, 20u);
  EXPECT_EQ(trained_->database->document_count(), 38u);
  EXPECT_TRUE(trained_->database->built());
  EXPECT_GT(report.leaves, 50u);
  const auto& classes = trained_->database->classes();
  EXPECT_EQ(std::count(classes.begin(), classes.end(), "background"), 1);
  EXPECT_EQ(classes.size(), 4u);
}

TEST_F(VocabularyTreeFrameRecognizerTest, SlidingWindowsFindAPastedModel) {
  cv::Rect2d truth;
  const cv::Mat frame = SceneWithGraffiti(&truth);
  VocabularyTreeFrameRecognizer recognizer(trained_->database, SlidingOptions(), "vt:test");
  EXPECT_EQ(recognizer.Name(), "vt:test");
  std::vector<StageTime> stages;
  const std::vector<Detection> detections = recognizer.Recognize(frame, 12, stages);
  ASSERT_FALSE(detections.empty());
  bool found = false;
  for (const Detection& d : detections) {
    EXPECT_EQ(d.method, RecognitionMethod::kVocabularyTree);
    EXPECT_EQ(d.frame_sequence, 12u);
    EXPECT_GE(d.inliers, recognizer.options().detector.min_features_per_window);
    EXPECT_GE(d.score, 0.0);
    EXPECT_LE(d.score, 1.0);
    found |= d.object == "graf1.png" && IntersectionOverUnion(truth, d.box) >= 0.5;
  }
  EXPECT_TRUE(found) << detections.size() << " detections, first " << detections[0].object;
  // The strongest detection is the pasted object.
  EXPECT_EQ(detections[0].object, "graf1.png");
  EXPECT_EQ(recognizer.last_windows().size(), recognizer.last_statistics().windows);
  EXPECT_GT(recognizer.last_feature_count(), 50u);
}

TEST_F(VocabularyTreeFrameRecognizerTest, StagesAreNamedAndOrderedTheSameEveryFrame) {
  cv::Rect2d truth;
  const cv::Mat frame = SceneWithGraffiti(&truth);
  for (const WindowSource source : {WindowSource::kSlidingWindows, WindowSource::kFloodCanny}) {
    VocabularyTreeRecognizerOptions options = SlidingOptions();
    options.detector.windows = source;
    VocabularyTreeFrameRecognizer recognizer(trained_->database, options);
    for (int run = 0; run < 2; ++run) {
      std::vector<StageTime> stages;
      recognizer.Recognize(run == 0 ? frame : ClutterFrame("fruits.jpg", kFrame), run, stages);
      ASSERT_EQ(stages.size(), 5u);
      const char* names[] = {"features", "words", "windows", "classification", "nms"};
      for (size_t s = 0; s < stages.size(); ++s) {
        EXPECT_EQ(stages[s].stage, names[s]);
        EXPECT_GE(stages[s].milliseconds, 0.0);
      }
      EXPECT_GT(stages[0].milliseconds, 0.0) << "features were extracted";
    }
  }
}

TEST_F(VocabularyTreeFrameRecognizerTest, NonMaximaSuppressionKeepsNoOverlappingPairOfOneObject) {
  cv::Rect2d truth;
  const cv::Mat frame = SceneWithGraffiti(&truth);
  VocabularyTreeRecognizerOptions options = SlidingOptions();
  options.non_maxima_suppression = false;
  VocabularyTreeFrameRecognizer all(trained_->database, options);
  options.non_maxima_suppression = true;
  VocabularyTreeFrameRecognizer suppressed(trained_->database, options);
  std::vector<StageTime> stages_all, stages_nms;
  const auto without = all.Recognize(frame, 0, stages_all);
  const auto with = suppressed.Recognize(frame, 0, stages_nms);
  EXPECT_EQ(stages_all.back().milliseconds, 0.0) << "nms off costs nothing";
  EXPECT_GT(without.size(), with.size()) << "overlapping sliding windows fire on one object";
  EXPECT_EQ(with.size(), SuppressNonMaxima(without).size());
  for (size_t a = 0; a < with.size(); ++a)
    for (size_t b = a + 1; b < with.size(); ++b)
      if (with[a].object == with[b].object) {
        EXPECT_LE(BoxOverlap(with[a].box, with[b].box), 0.5);
      }
  // The strongest detection survives.
  ASSERT_FALSE(with.empty());
  double best = 0;
  for (const Detection& d : without) best = std::max(best, d.score);
  EXPECT_DOUBLE_EQ(with[0].score, best);
}

TEST_F(VocabularyTreeFrameRecognizerTest, RecognizeFeaturesEqualsRecognizeAndReportsNoFeatureTime) {
  cv::Rect2d truth;
  const cv::Mat frame = SceneWithGraffiti(&truth);
  VocabularyTreeFrameRecognizer recognizer(trained_->database, SlidingOptions());
  std::vector<StageTime> stages;
  const auto direct = recognizer.Recognize(frame, 3, stages);
  const FeatureSet features = DetectFeatures(frame, "D");
  std::vector<StageTime> given_stages;
  const auto given = recognizer.RecognizeFeatures(frame, features, 3, given_stages);
  ASSERT_EQ(given.size(), direct.size());
  for (size_t i = 0; i < given.size(); ++i) {
    EXPECT_EQ(given[i].object, direct[i].object);
    EXPECT_EQ(given[i].box, direct[i].box);
  }
  ASSERT_EQ(given_stages.size(), 5u);
  EXPECT_EQ(given_stages[0].milliseconds, 0.0);
}

TEST_F(VocabularyTreeFrameRecognizerTest, DetectInWindowsEqualsDetectAndCountsOffGridWindowsDirectly) {
  cv::Rect2d truth;
  const cv::Mat frame = SceneWithGraffiti(&truth);
  const FeatureSet features = DetectFeatures(frame, "D");
  std::vector<cv::Point2f> positions;
  for (const Feature& f : features.features) positions.push_back(f.position);
  const cv::Mat bytes = SiftDescriptorsToBytes(features.descriptors);
  VocabularyTreeDetectorOptions options = SlidingOptions().detector;
  const VocabularyTreeDetector detector(trained_->database, options);
  const auto whole = detector.Detect(frame, positions, bytes, 5);
  const FrameWords words = QuantizeFrame(*trained_->database, positions, bytes);
  const auto windows = detector.ProposeWindows(frame);
  const auto stepwise = detector.DetectInWindows(frame.size(), words, windows, 5);
  ASSERT_EQ(whole.size(), stepwise.size());
  for (size_t i = 0; i < whole.size(); ++i) EXPECT_EQ(whole[i].box, stepwise[i].box);

  // Windows off the 20 px grid (shifted by 7 px) with integral images on: counted directly, so
  // the same as a detector without integral images.
  std::vector<cv::Rect> shifted;
  for (const cv::Rect& w : windows)
    if (w.x + w.width + 7 <= frame.cols && w.y + w.height + 7 <= frame.rows)
      shifted.push_back(w + cv::Point(7, 7));
  options.use_integral_images = false;
  const VocabularyTreeDetector direct(trained_->database, options);
  DetectionStatistics integral_stats, direct_stats;
  const auto a = detector.DetectInWindows(frame.size(), words, shifted, 5, &integral_stats);
  const auto b = direct.DetectInWindows(frame.size(), words, shifted, 5, &direct_stats);
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].box, b[i].box);
    EXPECT_EQ(a[i].object, b[i].object);
    EXPECT_EQ(a[i].inliers, b[i].inliers);
  }
  EXPECT_EQ(integral_stats.windows_evaluated, direct_stats.windows_evaluated);
}

TEST_F(VocabularyTreeFrameRecognizerTest, ClutterWindowsMostlyGoToTheBackgroundClass) {
  // A clutter frame with no model in it (and not a background document): most windows go to the
  // background class.
  const cv::Mat frame = ClutterFrame("leuvenA.jpg", kFrame);
  VocabularyTreeRecognizerOptions options = SlidingOptions();
  options.non_maxima_suppression = false;
  VocabularyTreeFrameRecognizer recognizer(trained_->database, options);
  std::vector<StageTime> stages;
  const auto detections = recognizer.Recognize(frame, 0, stages);
  const DetectionStatistics& stats = recognizer.last_statistics();
  ASSERT_GT(stats.windows_evaluated, 0u);
  EXPECT_GT(stats.background, stats.reported) << stats.reported << " reported";
  EXPECT_EQ(stats.reported, detections.size());
  EXPECT_EQ(stats.windows_evaluated, stats.reported + stats.background + stats.rejected_by_ratio);
}

TEST_F(VocabularyTreeFrameRecognizerTest, Uint8SignaturesGiveTheSameDocumentsNearlyTheSameDistances) {
  const VocabularyDatabase bytes = trained_->database->Reindexed(
      {SignatureWords::kAllNodes, SignatureNorm::kL1, SignatureStorage::kUint8});
  EXPECT_EQ(bytes.options().storage, SignatureStorage::kUint8);
  EXPECT_EQ(bytes.document_count(), trained_->database->document_count());
  EXPECT_EQ(bytes.classes(), trained_->database->classes());
  EXPECT_LT(bytes.memory().signatures_bytes, trained_->database->memory().signatures_bytes);
  const cv::Mat model = ModelPhoto("box.png", 140);
  const cv::Mat descriptors = SiftDescriptorsToBytes(DetectFeatures(model, "D").descriptors);
  const auto exact = trained_->database->Query(descriptors, 3);
  const auto rounded = bytes.Query(descriptors, 3);
  ASSERT_EQ(exact.size(), 3u);
  ASSERT_EQ(rounded.size(), 3u);
  EXPECT_EQ(trained_->database->label_of(exact[0].document), "box.png");
  EXPECT_EQ(bytes.label_of(rounded[0].document), "box.png");
  EXPECT_NEAR(rounded[0].distance, exact[0].distance, 0.05);
  EXPECT_THROW(
      trained_->database->Reindexed({SignatureWords::kLeaves, SignatureNorm::kL1, SignatureStorage::kUint8}),
      std::invalid_argument);
}

TEST_F(VocabularyTreeFrameRecognizerTest, RejectsBadConstruction) {
  EXPECT_THROW(VocabularyTreeFrameRecognizer recognizer(nullptr), std::invalid_argument);
  const auto unbuilt = std::make_shared<const VocabularyDatabase>(trained_->tree);
  EXPECT_THROW(VocabularyTreeFrameRecognizer recognizer(unbuilt), std::invalid_argument);
  VocabularyTreeRecognizerOptions options;
  options.detectors = "XYZ";
  EXPECT_THROW(VocabularyTreeFrameRecognizer recognizer(trained_->database, options), std::invalid_argument);
  // The tree records the detectors it was trained on ("D"): frames described otherwise are refused.
  EXPECT_EQ(trained_->tree->detectors(), "D");
  options.detectors = "M";
  std::string error = ConstructionError(options);
  EXPECT_NE(error.find("trained on detectors \"D\""), std::string::npos) << error;
  // ... and so are frames described with other feature options than the tree records.
  ASSERT_TRUE(trained_->tree->feature_options().has_value());
  options = {};
  options.features = *trained_->tree->feature_options();
  options.features->dog.first_octave_scale = 1.5;
  error = ConstructionError(options);
  EXPECT_NE(error.find("dog.first_octave_scale: 1.5 against 2"), std::string::npos) << error;
  options = {};
  options.nms_max_overlap = 1.5;
  EXPECT_THROW(VocabularyTreeFrameRecognizer recognizer(trained_->database, options), std::invalid_argument);
  options = {};
  options.detector.ratio_delta = -0.1;
  EXPECT_THROW(VocabularyTreeFrameRecognizer recognizer(trained_->database, options), std::invalid_argument);
  VocabularyTreeFrameRecognizer recognizer(trained_->database);
  std::vector<StageTime> stages;
  EXPECT_ANY_THROW(recognizer.Recognize(cv::Mat(), 0, stages));
}

TEST(VocabularyRecognizerTraining, ModelVersionsAreScaledAndSqueezedNeverUpscaled) {
  VocabularyRecognizerTrainingOptions options;
  options.model_sides_px = {400, 200, 100};
  options.model_squeezes = {1.0, 0.5};
  const cv::Mat image(150, 300, CV_8UC3, cv::Scalar(0, 0, 0));
  const std::vector<cv::Mat> versions = ModelDocumentImages(image, options);
  // 400 is above the image's 300 px: it becomes the image's own size.
  ASSERT_EQ(versions.size(), 6u);
  EXPECT_EQ(versions[0].size(), cv::Size(300, 150));
  EXPECT_EQ(versions[1].size(), cv::Size(150, 150));
  EXPECT_EQ(versions[2].size(), cv::Size(200, 100));
  EXPECT_EQ(versions[3].size(), cv::Size(100, 100));
  EXPECT_EQ(versions[4].size(), cv::Size(100, 50));
  EXPECT_EQ(versions[5].size(), cv::Size(50, 50));
  options.model_sides_px = {300, 400};  // both the image's own size: one version per squeeze
  EXPECT_EQ(ModelDocumentImages(image, options).size(), 2u);
}

TEST(VocabularyRecognizerTraining, BackgroundWindowsStayOffObjectsAndBadInputIsRejected) {
  const cv::Mat model = ModelPhoto("graf1.png", 200);
  const cv::Mat clutter = ClutterFrame("fruits.jpg", kFrame);
  if (model.empty() || clutter.empty()) GTEST_SKIP() << "opencv-doc photos missing";
  VocabularyRecognizerTrainingOptions options = SmallTraining();
  options.model_sides_px = {200};
  options.model_squeezes = {1.0};
  // The whole frame is an object: no background window may be taken from it.
  const BackgroundImage covered{clutter, {cv::Rect2d(0, 0, kFrame.width, kFrame.height)}};
  const auto trained = TrainVocabularyRecognizer({{"graf1", model}}, {covered}, options);
  EXPECT_EQ(trained.report.model_documents, 1u);
  EXPECT_EQ(trained.report.background_documents, 0u);
  EXPECT_EQ(trained.database->classes(), std::vector<std::string>{"graf1"});

  // An untextured model gives no document and is reported.
  const cv::Mat flat(200, 200, CV_8UC3, cv::Scalar(90, 120, 170));
  const auto partial = TrainVocabularyRecognizer({{"graf1", model}, {"plain", flat}}, {}, options);
  EXPECT_EQ(partial.report.untrained_labels, std::vector<std::string>{"plain"});
  EXPECT_THROW(TrainVocabularyRecognizer({{"plain", flat}}, {}, options), std::invalid_argument);
  EXPECT_THROW(TrainVocabularyRecognizer({{"background", model}}, {}, options), std::invalid_argument);
  EXPECT_THROW(TrainVocabularyRecognizer({{"", model}}, {}, options), std::invalid_argument);
  VocabularyRecognizerTrainingOptions bad = options;
  bad.model_squeezes = {1.5};
  EXPECT_THROW(TrainVocabularyRecognizer({{"graf1", model}}, {}, bad), std::invalid_argument);
  bad = options;
  bad.background_min_side_px = 200;
  bad.background_max_side_px = 100;
  EXPECT_THROW(TrainVocabularyRecognizer({{"graf1", model}}, {}, bad), std::invalid_argument);
  bad = options;
  bad.detectors = "nope";
  EXPECT_THROW(TrainVocabularyRecognizer({{"graf1", model}}, {}, bad), std::invalid_argument);
}

}  // namespace
}  // namespace robotd::perception
