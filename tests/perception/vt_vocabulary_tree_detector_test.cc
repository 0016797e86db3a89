#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>
#include <random>
#include <stdexcept>

#include "perception/support/vt_synthetic_descriptors.h"
#include "perception/vocabulary_tree/non_maxima_suppression.h"
#include "perception/vocabulary_tree/vocabulary_tree_detector.h"
#include "perception/vocabulary_tree/vocabulary_tree_training.h"

namespace robotd::perception {
namespace {

// Classes own disjoint clusters: "box" 0-7, "cup" 8-15, "background" 16-23.
class VocabularyTreeDetectorTest : public ::testing::Test {
 protected:
  static constexpr int kClustersPerClass = 8;

  void SetUp() override {
    centers_ = test_support::MakeHierarchicalCenters(6, 4, 15.0, 301);
    const auto training = test_support::SampleAllClusters(centers_, 12, 6.0, 302);
    VocabularyTrainingOptions options;
    options.shape = {4, 3};
    options.num_threads = 1;
    auto tree = std::make_shared<VocabularyTree>(TrainVocabularyTree(training.descriptors, options));
    auto database = std::make_shared<VocabularyDatabase>(tree);
    const char* labels[] = {"box", "cup", "background"};
    for (int c = 0; c < 3; ++c) {
      for (int d = 0; d < 4; ++d) database->AddDocument(Sample(c, 30), labels[c]);
    }
    database->Build();
    database_ = database;
  }

  // Descriptors of one class: random clusters among its own.
  cv::Mat Sample(int class_index, int count) {
    std::vector<cv::Mat> rows;
    for (int i = 0; i < count; ++i) {
      const int cluster = class_index * kClustersPerClass + static_cast<int>(rng_() % kClustersPerClass);
      rows.push_back(test_support::SampleAround(centers_, cluster, 1, 6.0, rng_));
    }
    cv::Mat all;
    cv::vconcat(rows, all);
    return all;
  }

  // Features of `class_index` scattered inside `area`.
  void Scatter(int class_index, const cv::Rect& area, int count) {
    std::uniform_real_distribution<float> x(area.x, area.x + area.width - 0.01f);
    std::uniform_real_distribution<float> y(area.y, area.y + area.height - 0.01f);
    const cv::Mat descriptors = Sample(class_index, count);
    for (int i = 0; i < count; ++i) {
      positions_.emplace_back(x(rng_), y(rng_));
      descriptors_.push_back(descriptors.row(i));
    }
  }

  cv::Mat centers_;
  std::mt19937_64 rng_{303};
  std::shared_ptr<const VocabularyDatabase> database_;
  std::vector<cv::Point2f> positions_;
  cv::Mat descriptors_;
};

TEST_F(VocabularyTreeDetectorTest, SlidingWindowsFindObjectsAndIntegralEqualsDirect) {
  const cv::Mat image(240, 320, CV_8UC1, cv::Scalar(0));
  const cv::Rect box_area(20, 20, 80, 80);
  const cv::Rect cup_area(200, 120, 80, 80);
  Scatter(0, box_area, 60);
  Scatter(1, cup_area, 60);
  Scatter(2, cv::Rect(0, 0, 320, 240), 60);

  VocabularyTreeDetectorOptions options;
  options.windows = WindowSource::kSlidingWindows;
  options.sliding = {20, 80, 120};
  options.min_features_per_window = 15;
  const VocabularyTreeDetector integral(database_, options);
  DetectionStatistics stats;
  const auto detections = integral.Detect(image, positions_, descriptors_, 42, &stats);
  EXPECT_EQ(stats.windows, SlidingWindows(image.size(), options.sliding).size());
  EXPECT_GT(stats.windows_evaluated, 0u);
  EXPECT_EQ(stats.reported, detections.size());
  ASSERT_FALSE(detections.empty());

  options.use_integral_images = false;
  const VocabularyTreeDetector direct(database_, options);
  const auto direct_detections = direct.Detect(image, positions_, descriptors_, 42);
  ASSERT_EQ(direct_detections.size(), detections.size());
  for (size_t i = 0; i < detections.size(); ++i) {
    EXPECT_EQ(direct_detections[i].box, detections[i].box);
    EXPECT_EQ(direct_detections[i].object, detections[i].object);
    EXPECT_EQ(direct_detections[i].score, detections[i].score);
  }

  // After NMS the best box of each object overlaps its true area (eq. 5.3).
  const auto kept = SuppressNonMaxima(detections);
  bool found_box = false, found_cup = false;
  for (const Detection& d : kept) {
    EXPECT_EQ(d.method, RecognitionMethod::kVocabularyTree);
    EXPECT_EQ(d.frame_sequence, 42u);
    EXPECT_GE(d.inliers, 15);
    EXPECT_GT(d.score, 0.0);
    EXPECT_LE(d.score, 1.0);
    EXPECT_NE(d.object, "background");
    if (d.object == "box" && BoxOverlap(d.box, box_area) >= 0.5) found_box = true;
    if (d.object == "cup" && BoxOverlap(d.box, cup_area) >= 0.5) found_cup = true;
  }
  EXPECT_TRUE(found_box);
  EXPECT_TRUE(found_cup);
  EXPECT_LT(kept.size(), detections.size());
}

TEST_F(VocabularyTreeDetectorTest, FloodCannyWindowsOnSegmentedObject) {
  cv::Mat image(240, 320, CV_8UC1, cv::Scalar(40));
  const cv::Rect box_area(100, 60, 120, 100);
  cv::rectangle(image, box_area, cv::Scalar(200), cv::FILLED);
  Scatter(0, box_area, 80);
  Scatter(2, cv::Rect(0, 0, 320, 240), 40);
  VocabularyTreeDetectorOptions options;
  options.windows = WindowSource::kFloodCanny;
  options.floodcanny.max_region_area_fraction = 0.5;
  const VocabularyTreeDetector detector(database_, options);
  DetectionStatistics stats;
  const auto detections = detector.Detect(image, positions_, descriptors_, 7, &stats);
  EXPECT_EQ(stats.windows, 5u);  // one region, five windows
  bool found = false;
  for (const Detection& d : detections)
    found = found || (d.object == "box" && BoxOverlap(d.box, box_area) >= 0.5);
  EXPECT_TRUE(found);
}

TEST_F(VocabularyTreeDetectorTest, RatioFilterAndBackgroundRejectMixedWindows) {
  const cv::Mat image(240, 320, CV_8UC1, cv::Scalar(0));
  Scatter(2, cv::Rect(0, 0, 320, 240), 300);  // clutter only
  VocabularyTreeDetectorOptions options;
  options.windows = WindowSource::kSlidingWindows;
  options.sliding = {20, 80, 120};
  const VocabularyTreeDetector detector(database_, options);
  DetectionStatistics stats;
  const auto detections = detector.Detect(image, positions_, descriptors_, 0, &stats);
  EXPECT_GT(stats.background, 0u);
  EXPECT_EQ(stats.background + stats.rejected_by_ratio + stats.reported, stats.windows_evaluated);
  EXPECT_LT(detections.size(), stats.windows_evaluated / 10 + 1);
}

TEST_F(VocabularyTreeDetectorTest, RejectsBadOptionsAndUnbuiltDatabase) {
  VocabularyTreeDetectorOptions options;
  options.ratio_delta = 1.5;
  EXPECT_THROW(VocabularyTreeDetector(database_, options), std::invalid_argument);
  options = {};
  options.windows = WindowSource::kSlidingWindows;
  options.sliding.min_side_px = 150;
  EXPECT_THROW(VocabularyTreeDetector(database_, options), std::invalid_argument);
  auto unbuilt = std::make_shared<VocabularyDatabase>(database_->shared_tree());
  EXPECT_THROW(VocabularyTreeDetector(unbuilt, {}), std::invalid_argument);
}

}  // namespace
}  // namespace robotd::perception
