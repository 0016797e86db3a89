#include <gtest/gtest.h>

#include <functional>
#include <memory>
#include <numbers>

#include "perception/sift_recognition/sift_presets.h"
#include "perception/sift_recognition/sift_recognizer.h"
#include "perception/support/sift_recognition_scenes.h"

namespace robotd::perception {
namespace {

using test_support::ClutterFrame;
using test_support::ModelPhoto;
using test_support::PasteAffine;
using test_support::SimilarityPose;

// Three textured models; the test scenes use the first.
std::shared_ptr<SiftObjectDatabase> MakeDatabase() {
  auto database = std::make_shared<SiftObjectDatabase>("D");
  for (const char* name : {"graf1.png", "box.png", "starry_night.jpg"}) {
    const cv::Mat photo = ModelPhoto(name, 220);
    if (photo.empty()) return nullptr;
    database->AddObject(name, {ModelImage{photo, {}, {}}});
  }
  return database;
}

std::vector<cv::Point2d> Corners(const cv::Matx23d& a, cv::Size size) {
  std::vector<cv::Point2d> corners;
  for (const cv::Point2d p : {cv::Point2d(0, 0), cv::Point2d(size.width - 1, 0),
                              cv::Point2d(size.width - 1, size.height - 1), cv::Point2d(0, size.height - 1)})
    corners.emplace_back(a(0, 0) * p.x + a(0, 1) * p.y + a(0, 2), a(1, 0) * p.x + a(1, 1) * p.y + a(1, 2));
  return corners;
}

// The first three model features (in index order) whose pairwise distances all satisfy
// `side_ok` and whose triangle is larger than `min_area` px^2; empty when there are none.
std::vector<int> FindFeatureTriangle(const FeatureSet& model, const std::function<bool(double)>& side_ok,
                                     double min_area) {
  for (size_t a = 0; a < model.size(); ++a)
    for (size_t b = a + 1; b < model.size(); ++b)
      for (size_t c = b + 1; c < model.size(); ++c) {
        const cv::Point2f pa = model.features[a].position, pb = model.features[b].position,
                          pc = model.features[c].position;
        const double area = std::abs((pb - pa).cross(pc - pa)) / 2;
        if (side_ok(cv::norm(pa - pb)) && side_ok(cv::norm(pa - pc)) && side_ok(cv::norm(pb - pc)) &&
            area > min_area)
          return {int(a), int(b), int(c)};
      }
  return {};
}

// Copies of the model features `indices` in a frame at half size, moved by (60, 40), with their
// descriptors: exact matches of one pose; `turn_rad` is added to each orientation.
FeatureSet HalfSizeCopies(const FeatureSet& model, const std::vector<int>& indices, float turn_rad = 0) {
  FeatureSet frame;
  for (int f : indices) {
    Feature feature = model.features[f];
    feature.position = feature.position * 0.5f + cv::Point2f(60, 40);
    feature.scale *= 0.5f;
    feature.orientation_rad += turn_rad;
    frame.features.push_back(feature);
    frame.descriptors.push_back(model.descriptors.row(f));
  }
  return frame;
}

class SiftRecognizerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    database_ = MakeDatabase();
    if (!database_) GTEST_SKIP() << "opencv-doc photos missing";
  }
  std::shared_ptr<SiftObjectDatabase> database_;
};

TEST_F(SiftRecognizerTest, FindsAnAffinelyWarpedModelAndRecoversItsCorners) {
  const cv::Mat model = ModelPhoto("graf1.png", 220);
  cv::Mat frame = ClutterFrame("building.jpg", {400, 300});
  // Rotation, scale and a shear: a full affine transform.
  const cv::Matx23d pose(0.85, -0.30, 120, 0.18, 0.80, 60);
  PasteAffine(frame, model, pose);
  SiftRecognizer recognizer(database_);
  SiftRecognitionStatistics statistics;
  const std::vector<Detection> detections = recognizer.Recognize(frame, 7, &statistics);
  ASSERT_EQ(detections.size(), 1u) << "matches " << statistics.matches << ", clusters "
                                   << statistics.clusters;
  const Detection& found = detections[0];
  EXPECT_EQ(found.object, "graf1.png");
  EXPECT_EQ(found.frame_sequence, 7u);
  EXPECT_TRUE(found.has_affine);
  EXPECT_GE(found.inliers, 10);
  const std::vector<cv::Point2d> expected = Corners(pose, model.size());
  ASSERT_EQ(found.outline.size(), 4u);
  for (size_t i = 0; i < 4; ++i) EXPECT_LT(cv::norm(found.outline[i] - expected[i]), 3.0) << "corner " << i;
  EXPECT_GT(statistics.frame_features, 0u);
  EXPECT_GT(statistics.matches, 10u);
  EXPECT_GE(statistics.clusters, 1u);
}

TEST_F(SiftRecognizerTest, ReportsNoObjectThatIsNotInTheFrame) {
  cv::Mat frame = ClutterFrame("building.jpg", {400, 300});
  PasteAffine(frame, ModelPhoto("box.png", 220), SimilarityPose(0.9, 0.3, {150, 40}));
  SiftRecognizer recognizer(database_);
  for (const Detection& detection : recognizer.Recognize(frame)) EXPECT_EQ(detection.object, "box.png");
  const cv::Mat clutter_only = ClutterFrame("building.jpg", {400, 300});
  EXPECT_TRUE(recognizer.Recognize(clutter_only).empty());
}

TEST_F(SiftRecognizerTest, TwoInstancesOfOneObjectGiveTwoDetections) {
  const cv::Mat model = ModelPhoto("graf1.png", 160);
  cv::Mat frame = ClutterFrame("building.jpg", {420, 260});
  PasteAffine(frame, model, SimilarityPose(1.0, 0.0, {20, 60}));
  PasteAffine(frame, model, SimilarityPose(0.9, -0.4, {235, 90}));
  SiftRecognizer recognizer(database_);
  const std::vector<Detection> detections = recognizer.Recognize(frame);
  ASSERT_EQ(detections.size(), 2u);
  EXPECT_EQ(detections[0].object, "graf1.png");
  EXPECT_EQ(detections[1].object, "graf1.png");
  const double left = std::min(detections[0].box.x, detections[1].box.x);
  const double right = std::max(detections[0].box.x, detections[1].box.x);
  EXPECT_NEAR(left, 20, 4);
  EXPECT_GT(right, 200);
}

TEST_F(SiftRecognizerTest, EveryTable52PresetFindsAClearObject) {
  cv::Mat frame = ClutterFrame("building.jpg", {400, 300});
  PasteAffine(frame, ModelPhoto("graf1.png", 220), SimilarityPose(0.9, 0.2, {110, 50}));
  for (const char* preset : {"config1", "config2", "config3", "config4", "config5"}) {
    SiftRecognizer recognizer(database_, SiftRecognitionPreset(preset));
    const std::vector<Detection> detections = recognizer.Recognize(frame);
    ASSERT_FALSE(detections.empty()) << preset;
    EXPECT_EQ(detections[0].object, "graf1.png") << preset;
  }
}

TEST_F(SiftRecognizerTest, RejectsADatabaseOfOtherDetectorsAndBadOptions) {
  EXPECT_THROW(SiftRecognizer(database_, SiftRecognitionPreset("config6")), std::invalid_argument);
  SiftRecognizerOptions options;
  options.min_matches = 2;
  EXPECT_THROW(SiftRecognizer(database_, options), std::invalid_argument);
  EXPECT_THROW(SiftRecognizer(nullptr), std::invalid_argument);
  EXPECT_THROW(SiftRecognizer(std::make_shared<SiftObjectDatabase>("D")), std::invalid_argument);
}

TEST_F(SiftRecognizerTest, RefusesToRunOnADatabaseChangedAfterConstruction) {
  SiftRecognizer recognizer(database_);
  database_->RemoveObject("box.png");
  EXPECT_THROW(recognizer.Recognize(ClutterFrame("building.jpg", {200, 150})), std::logic_error);
}

// A pose whose inliers are one cluster of features a few pixels apart plus one more place: the
// affine fits them exactly, but they are two places, not the three min_matches asks for. The same
// features give a detection when every match counts (distinct_location_fraction 0).
TEST_F(SiftRecognizerTest, InliersAtTooFewPlacesAreNoDetection) {
  const FeatureSet& model = database_->objects()[0].views[0].features;
  // Three model features within 5 px of each other (not at one point: the affine must be
  // determined), and one far from them.
  const std::vector<int> cluster = FindFeatureTriangle(model, [](double d) { return d < 5; }, 1);
  ASSERT_FALSE(cluster.empty()) << "no three DoG features within 5 px in the model";
  int far = -1;
  for (size_t f = 0; f < model.size() && far < 0; ++f)
    if (cv::norm(model.features[f].position - model.features[cluster[0]].position) > 80) far = int(f);
  ASSERT_GE(far, 0);
  // Their copies in a 400x300 frame at half size, moved by (60, 40): exact matches agreeing with
  // one pose, the three within 2.5 px of each other, under the 3 px minimum inlier threshold.
  const FeatureSet frame = HalfSizeCopies(model, {cluster[0], cluster[1], cluster[2], far});
  SiftRecognizerOptions every_match;
  every_match.distinct_location_fraction = 0;
  SiftRecognitionStatistics counted_all;
  const std::vector<Detection> found =
      SiftRecognizer(database_, every_match).RecognizeFeatures(frame, {400, 300}, 0, &counted_all);
  ASSERT_EQ(found.size(), 1u) << "the control: poses fitted " << counted_all.poses_fitted;
  EXPECT_EQ(found[0].object, "graf1.png");
  EXPECT_EQ(counted_all.rejected_clustered, 0u);
  SiftRecognitionStatistics statistics;
  EXPECT_TRUE(SiftRecognizer(database_).RecognizeFeatures(frame, {400, 300}, 0, &statistics).empty());
  EXPECT_EQ(statistics.rejected_clustered, 1u);
}

// Three matches whose positions fit one pose exactly but whose features are all turned by 90
// degrees against it (the positions say "no rotation", each feature says "a quarter turn"): the
// Hough bin agrees with itself, the affine fits, and only Lowe's check of orientation against the
// fitted pose tells that the matches do not describe it. With the check off they are a detection.
TEST_F(SiftRecognizerTest, InliersTurnedAgainstThePoseAreNoDetection) {
  const FeatureSet& model = database_->objects()[0].views[0].features;
  const std::vector<int> triple = FindFeatureTriangle(model, [](double d) { return d > 15 && d < 30; }, 80);
  ASSERT_FALSE(triple.empty()) << "no three DoG features 15-30 px apart in the model";
  // Positions at half size moved by (60, 40); orientations a quarter turn off that pose.
  const FeatureSet frame = HalfSizeCopies(model, triple, static_cast<float>(std::numbers::pi / 2));
  SiftRecognizerOptions position_only;
  position_only.max_orientation_error_rad = 0;
  SiftRecognitionStatistics control;
  const std::vector<Detection> found =
      SiftRecognizer(database_, position_only).RecognizeFeatures(frame, {400, 300}, 0, &control);
  ASSERT_EQ(found.size(), 1u) << "the control: clusters " << control.clusters << ", poses fitted "
                              << control.poses_fitted;
  EXPECT_EQ(control.rejected_disagreeing, 0u);
  SiftRecognitionStatistics statistics;
  EXPECT_TRUE(SiftRecognizer(database_).RecognizeFeatures(frame, {400, 300}, 0, &statistics).empty());
  EXPECT_EQ(statistics.rejected_disagreeing, 1u);
  EXPECT_EQ(statistics.poses_fitted, 1u);
}

TEST(SiftRecognizerDefaults, DistanceRatioFollowsTheThesisPerDetector) {
  EXPECT_FLOAT_EQ(DefaultDistanceRatio(DetectorKind::kDoG), 0.7f);
  EXPECT_FLOAT_EQ(DefaultDistanceRatio(DetectorKind::kHessianLaplace), 0.6f);
  EXPECT_FLOAT_EQ(DefaultDistanceRatio(DetectorKind::kHarrisAffine), 0.6f);
}

}  // namespace
}  // namespace robotd::perception
