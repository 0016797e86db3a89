// Perception options built in code are refused by the function or constructor that takes them,
// with a message naming the struct and the field (the same Check() the config readers call).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <opencv2/core.hpp>
#include <stdexcept>

#include "perception/evaluation/detection_scoring.h"
#include "perception/evaluation/recognition_evaluation.h"
#include "perception/features/detect_features.h"
#include "perception/features/image_attributes.h"
#include "perception/matching/descriptor_matching.h"
#include "perception/sift_recognition/affine_estimation.h"
#include "perception/sift_recognition/hough_clustering.h"
#include "perception/sift_recognition/hypothesis_heuristics.h"
#include "perception/sift_recognition/object_database.h"
#include "perception/sift_recognition/sift_recognizer.h"
#include "perception/vocabulary_tree/floodcanny.h"
#include "perception/vocabulary_tree/nearest_neighbor_classifier.h"
#include "perception/vocabulary_tree/sliding_windows.h"
#include "perception/vocabulary_tree/vocabulary_database.h"
#include "perception/vocabulary_tree/vocabulary_recognizer_training.h"
#include "perception/vocabulary_tree/vocabulary_tree_detector.h"
#include "perception/vocabulary_tree/vocabulary_tree_frame_recognizer.h"
#include "perception/vocabulary_tree/vocabulary_tree_training.h"
#include "support/error_of.h"

namespace robotd::perception {
namespace options_check_test {

using test_support::CheckErrorOf;
using test_support::ErrorOf;
using ::testing::HasSubstr;

std::string CheckError(const std::function<void()>& action) { return ErrorOf<std::invalid_argument>(action); }

cv::Mat Descriptors(int rows) {
  cv::Mat descriptors(rows, 128, CV_32F);
  cv::randu(descriptors, 0, 1);
  return descriptors;
}

TEST(PerceptionOptionsCheckTest, DefaultsPass) {
  EXPECT_NO_THROW(FeatureOptions{}.Check());
  EXPECT_NO_THROW(ImageAttributeOptions{}.Check());
  EXPECT_NO_THROW(MatchOptions{}.Check());
  EXPECT_NO_THROW(ScoringOptions{}.Check());
  EXPECT_NO_THROW(SequenceEvaluationOptions{}.Check());
  EXPECT_NO_THROW(IrlsOptions{}.Check());
  EXPECT_NO_THROW(RansacOptions{}.Check());
  EXPECT_NO_THROW(HoughOptions{}.Check());
  EXPECT_NO_THROW(HeuristicOptions{}.Check());
  EXPECT_NO_THROW(SiftRecognizerOptions{}.Check());
  EXPECT_NO_THROW(SlidingWindowOptions{}.Check());
  EXPECT_NO_THROW(FloodCannyOptions{}.Check());
  EXPECT_NO_THROW(NearestNeighborOptions{}.Check());
  EXPECT_NO_THROW(VocabularyDatabaseOptions{}.Check());
  EXPECT_NO_THROW(VocabularyTrainingOptions{}.Check());
  EXPECT_NO_THROW(VocabularyTreeDetectorOptions{}.Check());
  EXPECT_NO_THROW(VocabularyTreeRecognizerOptions{}.Check());
  EXPECT_NO_THROW(VocabularyRecognizerTrainingOptions{}.Check());
}

TEST(PerceptionOptionsCheckTest, FeatureDetectionRefusesEachDetectorsOptions) {
  const cv::Mat image(64, 64, CV_8UC1, cv::Scalar(128));
  FeatureOptions options;
  options.mser.max_area_fraction = 1.5;
  EXPECT_EQ(CheckError([&] { DetectFeatures(image, "M", options); }),
            "MserOptions.max_area_fraction: must be in (0, 1], got 1.5");
  options = {};
  options.covariant.num_octaves = 0;
  EXPECT_THAT(CheckError([&] { DetectFeatures(image, "HA", options); }),
              HasSubstr("CovariantOptions.num_octaves"));
  options = {};
  options.descriptor.patch_resolution = 2;
  EXPECT_EQ(CheckError([&] { DetectFeatures(image, "D", options); }),
            "DescriptorOptions.patch_resolution: must be >= 4, got 2");

  ImageAttributeOptions attributes;
  attributes.reduced_side_px = 0;
  EXPECT_EQ(CheckError([&] { ComputeImageAttributes(image, attributes); }),
            "ImageAttributeOptions.reduced_side_px: must be >= 1, got 0");
}

TEST(PerceptionOptionsCheckTest, MatchingRefusesRatioAndSearch) {
  const cv::Mat query = Descriptors(5), train = Descriptors(7);
  MatchOptions options;
  options.max_distance_ratio = 0;
  EXPECT_EQ(CheckError([&] { MatchDescriptors(query, train, options); }),
            "MatchOptions.max_distance_ratio: must be in (0, 1], got 0");
  // Also when there is nothing to match: the options are wrong whatever the data.
  EXPECT_THAT(CheckError([&] { MatchDescriptors(cv::Mat(0, 128, CV_32F), train, options); }),
              HasSubstr("MatchOptions.max_distance_ratio"));
  NeighborSearchOptions search{.kind = NeighborSearchKind::kKdForest, .kd_trees = 0};
  EXPECT_EQ(CheckError([&] { BuildNearestNeighborIndex(train, search); }),
            "NeighborSearchOptions.kd_trees: must be >= 1, got 0");
}

TEST(PerceptionOptionsCheckTest, EvaluationRefusesAnOverlapOutsideZeroToOne) {
  ScoringOptions scoring;
  scoring.min_overlap = 1.2;
  EXPECT_EQ(CheckError([&] { ScoreFrame(AnnotatedFrame{}, {}, scoring); }),
            "ScoringOptions.min_overlap: must be in (0, 1], got 1.2");
  SequenceEvaluationOptions evaluation;
  evaluation.scoring.min_overlap = 0;
  EXPECT_THAT(CheckErrorOf(evaluation), HasSubstr("ScoringOptions.min_overlap"));
}

TEST(PerceptionOptionsCheckTest, PoseEstimationRefusesItsOptions) {
  const std::vector<PointCorrespondence> points{{{0, 0}, {1, 1}}, {{10, 0}, {11, 1}}, {{0, 10}, {1, 11}}};
  IrlsOptions irls;
  irls.tukey_constant = 0;
  EXPECT_EQ(CheckError([&] { FitAffineIrls(points, irls); }),
            "IrlsOptions.tukey_constant: must be > 0, got 0");
  RansacOptions ransac;
  ransac.confidence = 1;
  EXPECT_EQ(CheckError([&] { FitAffineRansac(points, ransac); }),
            "RansacOptions.confidence: must be in (0, 1), got 1");
  HoughOptions hough;
  hough.scale_bin_factor = 1;
  EXPECT_EQ(CheckError([&] { ClusterPoseVotes({}, {}, hough); }),
            "HoughOptions.scale_bin_factor: must be > 1, got 1");
  HeuristicOptions heuristics;
  heuristics.max_scale = 0.01;  // below min_scale
  const std::vector<cv::Point2f> outline{{0, 0}, {10, 0}, {10, 10}, {0, 10}};
  EXPECT_EQ(CheckError([&] {
              CheckPosePlausibility(cv::Matx23d::eye(), outline, {640, 480}, heuristics);
            }),
            "HeuristicOptions.max_scale: must be >= 0.02, got 0.01");
}

TEST(PerceptionOptionsCheckTest, SiftRecognizerOptionsNameTheirField) {
  SiftRecognizerOptions options;
  options.neighbors = 1;
  EXPECT_EQ(CheckErrorOf(options), "SiftRecognizerOptions.neighbors: must be >= 2, got 1");
  options = {};
  options.detectors = "X";
  EXPECT_THAT(CheckErrorOf(options),
              HasSubstr("SiftRecognizerOptions.detectors: detector combination 'X': unknown label"));
  // The nested options are checked as the recognizer uses them.
  options = {};
  options.irls.max_cutoff_thresholds = -1;
  EXPECT_THAT(CheckErrorOf(options), HasSubstr("IrlsOptions.max_cutoff_thresholds"));
  // The constructor checks the options before it looks at the database (here an empty one).
  options.irls = {};
  options.min_matches = 2;
  auto database = std::make_shared<SiftObjectDatabase>("D");
  EXPECT_EQ(CheckError([&] { SiftRecognizer(database, options); }),
            "SiftRecognizerOptions.min_matches: must be >= 3, got 2");
}

TEST(PerceptionOptionsCheckTest, VocabularyTreeStagesRefuseTheirOptions) {
  SlidingWindowOptions sliding;
  sliding.max_side_px = 230;  // not a multiple of the 20 px step
  EXPECT_EQ(CheckError([&] {
              SlidingWindows({640, 480}, sliding);
            }),
            "SlidingWindowOptions.max_side_px: must be a multiple of step_px (20), got 230");
  FloodCannyOptions floodcanny;
  floodcanny.canny_high = 10;  // below canny_low
  EXPECT_EQ(CheckError([&] { SegmentFloodCanny(cv::Mat(32, 32, CV_8UC1, cv::Scalar(0)), floodcanny); }),
            "FloodCannyOptions.canny_high: must be >= 40, got 10");
  NearestNeighborOptions knn;
  knn.neighbors = 0;
  EXPECT_EQ(CheckErrorOf(knn), "NearestNeighborOptions.neighbors: must be >= 1, got 0");
  VocabularyTrainingOptions training;
  training.shape.branch_factor = 1;
  EXPECT_EQ(CheckError([&] { TrainVocabularyTree(Descriptors(20), training); }),
            "VocabularyTrainingOptions.shape.branch_factor: must be in [2, 65535], got 1");
  VocabularyDatabaseOptions database;
  database.norm = static_cast<SignatureNorm>(3);
  EXPECT_EQ(CheckErrorOf(database), "VocabularyDatabaseOptions.norm: must be kL1 or kL2, got 3");
  VocabularyTreeDetectorOptions detector;
  detector.ratio_delta = 1.5;
  EXPECT_EQ(CheckErrorOf(detector), "VocabularyTreeDetectorOptions.ratio_delta: must be in [0, 1], got 1.5");
  detector = {};
  detector.knn.neighbors = 0;
  EXPECT_THAT(CheckErrorOf(detector), HasSubstr("NearestNeighborOptions.neighbors"));
  VocabularyTreeRecognizerOptions recognizer;
  recognizer.nms_max_overlap = -0.1;
  EXPECT_EQ(CheckErrorOf(recognizer),
            "VocabularyTreeRecognizerOptions.nms_max_overlap: must be in [0, 1], got -0.1");
  VocabularyRecognizerTrainingOptions recognizer_training;
  recognizer_training.model_squeezes = {1.0, 1.5};
  EXPECT_EQ(CheckError([&] { ModelDocumentImages(cv::Mat(64, 64, CV_8UC1), recognizer_training); }),
            "VocabularyRecognizerTrainingOptions.model_squeezes: entries must be in (0, 1], got 1.5");
  recognizer_training = {};
  recognizer_training.tree.max_iterations = 0;
  EXPECT_THAT(CheckError([&] { TrainVocabularyRecognizer({}, {}, recognizer_training); }),
              HasSubstr("VocabularyTrainingOptions.max_iterations"));
}

}  // namespace options_check_test
}  // namespace robotd::perception
