// The daemon's recognition models and per-frame work (issue 15): model files loaded by policy,
// each unusable file named in the errors (never thrown), a vocabulary tree that does not record
// its detectors refused, and the worker running sift / vt / both on a frame, reduced or not, with
// detections in full-frame pixels.
#include "daemon/recognition_models.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "daemon/recognition_worker.h"
#include "perception/vocabulary_tree/vocabulary_recognizer_training.h"
#include "support/temp_dir.h"

namespace robotd {
namespace recognition_models_test {

cv::Mat Photo(const std::string& name, int width_px) {
  cv::Mat photo = cv::imread(std::string(ROBOTD_OPENCV_DATA_DIR) + "/" + name, cv::IMREAD_COLOR);
  if (photo.empty()) return photo;
  cv::resize(photo, photo, cv::Size(), double(width_px) / photo.cols, double(width_px) / photo.cols,
             cv::INTER_AREA);
  return photo;
}

class RecognitionModelsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    // As the daemon runs OpenCV (daemon.cc); also keeps ThreadSanitizer off TBB's uninstrumented
    // hand-offs.
    cv::setNumThreads(1);
    graffiti_ = Photo("graf1.png", 240);
    fruits_ = Photo("fruits.jpg", 240);
    if (graffiti_.empty() || fruits_.empty()) GTEST_SKIP() << "opencv-doc photos missing";
    perception::FeatureOptions features;
    features.dog.first_octave_scale = 1;
    perception::SiftObjectDatabase objects("D", features);
    objects.AddObject("graffiti", {perception::ModelImage{graffiti_, {}, {}}});
    objects.AddObject("fruits", {perception::ModelImage{fruits_, {}, {}}});
    objects.Save(dir_ / "objects.rdb");
    perception::VocabularyRecognizerTrainingOptions training;
    training.tree.shape = {4, 3};
    training.tree.num_threads = 1;
    training.model_sides_px = {240, 150};
    training.model_squeezes = {1.0};
    training.features = features;  // as the daemon's world models: one extraction serves both
    const auto trained =
        perception::TrainVocabularyRecognizer({{"graffiti", graffiti_}, {"fruits", fruits_}}, {}, training);
    trained.tree->Write(dir_ / "objects.vt");
    trained.database->Write(dir_ / "objects.vtdb");
  }

  // The graffiti model pasted at (200, 120) into a grey 640x480 frame.
  drivers::Frame FrameWithGraffiti() const {
    drivers::Frame frame;
    frame.image = cv::Mat(480, 640, CV_8UC3, cv::Scalar(90, 100, 110));
    graffiti_.copyTo(frame.image(cv::Rect(200, 120, graffiti_.cols, graffiti_.rows)));
    frame.sequence = 7;
    return frame;
  }

  test_support::TempDir dir_;
  cv::Mat graffiti_, fruits_;
};

TEST_F(RecognitionModelsTest, LoadsWhatThePolicyNeedsAndTheWorkerFindsTheObjectAtAnyScale) {
  RecognitionOptions options;
  options.policy = "both";
  auto models = std::make_shared<const RecognitionModels>(LoadRecognitionModels(options, dir_.path()));
  ASSERT_TRUE(models->errors.empty()) << models->errors.front();
  EXPECT_TRUE(models->Supports("both"));
  const nlohmann::json list = models->List();
  EXPECT_EQ(list["sift"]["objects"].size(), 2u);
  EXPECT_EQ(list["sift"]["first_octave_scale"], 1.0);
  EXPECT_EQ(list["vt"]["detectors"], "D");
  EXPECT_EQ(list["vt"]["first_octave_scale"], 1.0);
  EXPECT_TRUE(models->SharesFeatures());

  RecognitionWorker worker([models] { return models; });
  const cv::Rect2d truth(200, 120, graffiti_.cols, graffiti_.rows);
  for (double scale : {1.0, 0.5}) {
    const FrameWorkResult result = worker.Process(FrameWithGraffiti(), WorkPlan{"sift", scale});
    ASSERT_FALSE(result.detections.empty()) << "scale " << scale;
    const perception::Detection& best = result.detections.front();
    EXPECT_EQ(best.object, "graffiti");
    EXPECT_EQ(best.frame_sequence, 7u);
    // In full-frame pixels whatever the scale it ran at.
    EXPECT_GT((best.box & truth).area(), 0.7 * truth.area()) << "scale " << scale << " box " << best.box;
    EXPECT_EQ(result.stages.front().stage, scale < 1 ? "resize" : "sift.features");
  }
  const FrameWorkResult both = worker.Process(FrameWithGraffiti(), WorkPlan{"both", 1.0});
  bool sift_stage = false, vt_stage = false;
  for (const perception::StageTime& stage : both.stages) {
    sift_stage |= stage.stage == "sift.matching";
    vt_stage |= stage.stage == "vt.classification";
  }
  EXPECT_TRUE(sift_stage && vt_stage);
}

// With "both", the tree takes SIFT's features when the two were extracted alike, and extracts its
// own otherwise.
TEST_F(RecognitionModelsTest, BothExtractsFeaturesOnceWhenTheModelsWereExtractedAlike) {
  RecognitionOptions options;
  options.policy = "both";
  auto shared = std::make_shared<const RecognitionModels>(LoadRecognitionModels(options, dir_.path()));
  ASSERT_TRUE(shared->errors.empty()) << shared->errors.front();
  ASSERT_TRUE(shared->SharesFeatures());

  // The same tree recorded as trained at the doubled octave: no longer shareable.
  perception::VocabularyTree doubled = perception::VocabularyTree::Read(dir_ / "objects.vt");
  perception::FeatureOptions features;
  features.dog.first_octave_scale = 2;
  doubled.set_feature_options(features);
  std::filesystem::create_directories(dir_ / "doubled");
  std::filesystem::copy_file(dir_ / "objects.rdb", dir_ / "doubled/objects.rdb");
  std::filesystem::copy_file(dir_ / "objects.vtdb", dir_ / "doubled/objects.vtdb");
  doubled.Write(dir_ / "doubled/objects.vt");
  auto separate = std::make_shared<const RecognitionModels>(LoadRecognitionModels(options, dir_ / "doubled"));
  ASSERT_TRUE(separate->errors.empty()) << separate->errors.front();
  EXPECT_FALSE(separate->SharesFeatures());
  EXPECT_EQ(separate->List()["vt"]["first_octave_scale"], 2.0);

  auto vt_features_ms = [&](std::shared_ptr<const RecognitionModels> models) {
    RecognitionWorker worker([models] { return models; });
    const FrameWorkResult result = worker.Process(FrameWithGraffiti(), WorkPlan{"both", 1.0});
    double ms = -1;
    bool graffiti = false;
    for (const perception::StageTime& stage : result.stages)
      if (stage.stage == "vt.features") ms = stage.milliseconds;
    for (const perception::Detection& detection : result.detections)
      graffiti |= detection.object == "graffiti" && detection.method == perception::RecognitionMethod::kSift;
    EXPECT_TRUE(graffiti);
    return ms;
  };
  EXPECT_EQ(vt_features_ms(shared), 0.0);  // reused: no extraction of its own
  EXPECT_GT(vt_features_ms(separate), 0.0);
}

TEST_F(RecognitionModelsTest, UnusableFilesAreNamedNotThrownAndOnlyWhatThePolicyUsesIsRead) {
  std::ofstream(dir_ / "objects.vtdb") << "garbage";
  RecognitionOptions options;
  options.policy = "sift";
  EXPECT_TRUE(LoadRecognitionModels(options, dir_.path()).errors.empty());  // the VT files are not read
  options.policy = "both";
  RecognitionModels models = LoadRecognitionModels(options, dir_.path());
  ASSERT_EQ(models.errors.size(), 1u);
  EXPECT_NE(models.errors[0].find("objects.vtdb"), std::string::npos) << models.errors[0];
  EXPECT_TRUE(models.Supports("sift"));
  EXPECT_FALSE(models.Supports("both"));
  RecognitionWorker worker([&] { return std::make_shared<const RecognitionModels>(std::move(models)); });
  EXPECT_THROW(worker.Process(FrameWithGraffiti(), WorkPlan{"vt", 1.0}), std::runtime_error);

  options.objects = "missing.rdb";
  options.policy = "sift";
  models = LoadRecognitionModels(options, dir_.path());
  ASSERT_EQ(models.errors.size(), 1u);
  EXPECT_NE(models.errors[0].find("missing.rdb"), std::string::npos) << models.errors[0];
}

TEST_F(RecognitionModelsTest, ATreeThatDoesNotRecordItsDetectorsIsRefused) {
  perception::VocabularyTree tree = perception::VocabularyTree::Read(dir_ / "objects.vt");
  tree.set_detectors("");
  tree.Write(dir_ / "objects.vt");  // same fingerprint: the database still matches it
  RecognitionOptions options;
  options.policy = "vt";
  const RecognitionModels models = LoadRecognitionModels(options, dir_.path());
  ASSERT_EQ(models.errors.size(), 1u);
  EXPECT_NE(models.errors[0].find("does not record the detectors"), std::string::npos) << models.errors[0];
  EXPECT_FALSE(models.Supports("vt"));
}

TEST(RecognitionOptions, ChecksThePolicyAndTheFiles) {
  RecognitionOptions options;
  EXPECT_NO_THROW(options.Check());
  options.policy = "fast";
  EXPECT_THROW(options.Check(), std::invalid_argument);
  options = {};
  options.objects = "";
  EXPECT_THROW(options.Check(), std::invalid_argument);
  EXPECT_TRUE(PolicyUses("both", "vt"));
  EXPECT_FALSE(PolicyUses("sift", "vt"));
}

}  // namespace recognition_models_test
}  // namespace robotd
