// SIFT object recognition benchmark (issue 6): 640x480 frames, a 30-object database of opencv-doc
// photos (640 px model images, thesis 5.2), one core (cv::setNumThreads(1)). Frames are cluttered
// backgrounds (photos not in the database) with 0-2 database objects pasted under random affine
// poses, so the ground truth is exact. Prints per-stage milliseconds of our pipeline (features,
// matching, Hough, RANSAC+IRLS, heuristics) for several configurations and, side by side, the
// baseline a user would write with plain OpenCV: cv::SIFT, a BFMatcher ratio test per object and
// findHomography (RANSAC) per object; recall / precision of both from the evaluation harness.
//
//   bench_sift_recognition [--frames N] [--skip-baseline] [--default-malloc]
//
// By default glibc is told to keep large blocks (mmap threshold 64 MB, trim threshold 256 MB):
// with its defaults, the image pyramids of DoG extraction (tens of MB per frame) are mmapped and
// returned to the kernel on every frame, and faulting them back in costs up to 5x the DoG time on
// this (virtualized) machine. --default-malloc measures glibc's defaults.

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <memory>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/features2d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "bench/support/opencv_photos.h"
#include "core/heap_settings.h"
#include "perception/evaluation/recognition_evaluation.h"
#include "perception/features/detect_features.h"
#include "perception/sift_recognition/sift_presets.h"
#include "perception/sift_recognition/sift_recognizer.h"

namespace {

using namespace robotd::perception;
using Clock = std::chrono::steady_clock;

double Ms(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

// CPU time of this thread, milliseconds: on the shared, loaded machine wall time is inflated by
// waiting for a core; CPU time is what one free core would need.
double ThreadCpuMs() {
  timespec now{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &now);
  return now.tv_sec * 1e3 + now.tv_nsec / 1e6;
}

// clang-format off
const char* kObjects[30] = {
    "graf1.png", "box.png", "starry_night.jpg", "building.jpg", "fruits.jpg", "baboon.jpg", "leuvenA.jpg",
    "aero1.jpg", "butterfly.jpg", "messi5.jpg", "home.jpg", "board.jpg", "smarties.png", "HappyFish.jpg",
    "squirrel_cls.jpg", "ela_original.jpg", "apple.jpg", "orange.jpg", "chicky_512.png", "cards.png",
    "sudoku.png", "stuff.jpg", "rubberwhale1.png", "Blender_Suzanne1.jpg", "pic2.png", "text_defocus.jpg",
    "left01.jpg", "basketball1.png", "aloeL.jpg", "notes.png"};
const char* kBackgrounds[] = {"pic1.png", "pic3.png", "pic5.png", "pic6.png", "ellipses.jpg", "pca_test1.jpg",
                              "licenseplate_motion.jpg", "blox.jpg", "digits.png", "text_motion.jpg", "imageTextN.png",
                              "left.jpg"};
// clang-format on

cv::Mat ReadPhoto(const std::string& name) { return robotd::bench::ReadOpenCvPhoto("bench_sift_recognition", name); }

cv::Mat ResizeLongerSide(const cv::Mat& image, int side) {
  const double factor = static_cast<double>(side) / std::max(image.cols, image.rows);
  cv::Mat resized;
  cv::resize(image, resized, cv::Size(), factor, factor, factor < 1 ? cv::INTER_AREA : cv::INTER_LINEAR);
  return resized;
}

struct BenchFrame {
  cv::Mat image;
  AnnotatedFrame truth;
};

// A 2x2 mosaic of crops of background photos with up to two objects, one per half, under random affine poses.
std::vector<BenchFrame> MakeFrames(const std::vector<cv::Mat>& models, int count) {
  std::vector<cv::Mat> backgrounds;
  for (const char* name : kBackgrounds) backgrounds.push_back(ReadPhoto(name));
  cv::RNG rng(20260613);
  std::vector<BenchFrame> frames;
  for (int f = 0; f < count; ++f) {
    BenchFrame frame;
    frame.image = cv::Mat(480, 640, CV_8UC3);
    for (int tile = 0; tile < 4; ++tile) {
      const cv::Mat& background = backgrounds[rng.uniform(0, static_cast<int>(backgrounds.size()))];
      // A crop at the photo's own resolution (downscaling whole photos leaves too little clutter).
      cv::Mat source = background;
      if (source.cols < 320 || source.rows < 240) {
        const double grow = std::max(320.0 / source.cols, 240.0 / source.rows);
        cv::resize(background, source, cv::Size(), grow, grow, cv::INTER_LINEAR);
      }
      const int x = rng.uniform(0, source.cols - 320 + 1), y = rng.uniform(0, source.rows - 240 + 1);
      const cv::Mat piece = source(cv::Rect(x, y, 320, 240));
      piece.copyTo(frame.image(cv::Rect((tile % 2) * 320, (tile / 2) * 240, 320, 240)));
    }
    frame.truth.image = "frame" + std::to_string(f);
    frame.truth.sequence = static_cast<uint64_t>(f);
    const int objects = f % 6 == 5 ? 0 : 1 + (f % 2);
    int previous = -1;
    for (int k = 0; k < objects; ++k) {
      int index = rng.uniform(0, static_cast<int>(models.size()));
      if (index == previous) index = (index + 1) % static_cast<int>(models.size());
      previous = index;
      const cv::Mat& model = models[index];
      const double side = rng.uniform(170.0, 280.0);
      const double scale = side / std::max(model.cols, model.rows);
      const double angle = rng.uniform(-0.45, 0.45), shear = rng.uniform(-0.15, 0.15),
                   stretch = rng.uniform(0.85, 1.15);
      const cv::Matx22d linear =
          cv::Matx22d(std::cos(angle), -std::sin(angle), std::sin(angle), std::cos(angle)) *
          cv::Matx22d(scale * stretch, scale * shear, 0, scale / stretch);
      const cv::Point2d model_center(model.cols / 2.0, model.rows / 2.0);
      const double half = objects == 1 ? 320 : 160;
      const cv::Point2d target(
          objects == 1 ? 320 + rng.uniform(-120.0, 120.0) : half + k * 320 + rng.uniform(-30.0, 30.0),
          240 + rng.uniform(-90.0, 90.0));
      const cv::Point2d offset = target - cv::Point2d(linear * cv::Vec2d(model_center.x, model_center.y));
      const cv::Matx23d affine(linear(0, 0), linear(0, 1), offset.x, linear(1, 0), linear(1, 1), offset.y);
      cv::warpAffine(model, frame.image, cv::Mat(affine), frame.image.size(), cv::INTER_LINEAR,
                     cv::BORDER_TRANSPARENT);
      std::vector<cv::Point2f> corners;
      for (const cv::Point2d p :
           {cv::Point2d(0, 0), cv::Point2d(model.cols - 1, 0), cv::Point2d(model.cols - 1, model.rows - 1),
            cv::Point2d(0, model.rows - 1)})
        corners.emplace_back(static_cast<float>(affine(0, 0) * p.x + affine(0, 1) * p.y + affine(0, 2)),
                             static_cast<float>(affine(1, 0) * p.x + affine(1, 1) * p.y + affine(1, 2)));
      GroundTruthObject truth;
      truth.object = kObjects[index];
      truth.box = cv::Rect2d(cv::boundingRect(corners)) & cv::Rect2d(0, 0, 640, 480);
      frame.truth.objects.push_back(truth);
    }
    cv::Mat noise(frame.image.size(), CV_16SC3);
    rng.fill(noise, cv::RNG::NORMAL, 0, 2);
    cv::Mat noisy;
    frame.image.convertTo(noisy, CV_16S);
    noisy += noise;
    noisy.convertTo(frame.image, CV_8U);
    frames.push_back(std::move(frame));
  }
  return frames;
}

struct Row {
  std::string name;
  double features_ms = 0, matching_ms = 0, hough_ms = 0, fitting_ms = 0, heuristics_ms = 0, total_ms = 0;
  double features_cpu_ms = 0, rest_cpu_ms = 0;  // CPU time: features, everything after them
  double database_features = 0, frame_features = 0;
  DetectionCounts counts;
};

AnnotatedSequence SequenceOf(const std::vector<BenchFrame>& frames) {
  AnnotatedSequence sequence;
  sequence.name = "bench";
  for (const char* name : kObjects) sequence.objects.push_back({name, {}, "textured"});
  for (const BenchFrame& frame : frames) sequence.frames.push_back(frame.truth);
  return sequence;
}

Row RunOurs(const std::string& name, const std::vector<cv::Mat>& models,
            const std::vector<BenchFrame>& frames, SiftRecognizerOptions options, int max_features) {
  FeatureOptions features;
  features.max_features_per_detector = max_features;
  auto database = std::make_shared<SiftObjectDatabase>(options.detectors, features);
  for (size_t i = 0; i < models.size(); ++i)
    database->AddObject(kObjects[i], {ModelImage{models[i], {}, {}}});
  const SiftRecognizer recognizer(database, options);
  const AnnotatedSequence sequence = SequenceOf(frames);
  RecognitionEvaluation evaluation(sequence, name);
  Row row;
  row.name = name;
  row.database_features = static_cast<double>(database->FeatureCount());
  for (const BenchFrame& frame : frames) {
    const Clock::time_point start = Clock::now();
    const double cpu_start = ThreadCpuMs();
    const FeatureSet features_of_frame =
        DetectFeatures(frame.image, database->detectors(), database->feature_options());
    row.features_ms += Ms(start);
    const double cpu_features = ThreadCpuMs();
    row.features_cpu_ms += cpu_features - cpu_start;
    SiftRecognitionStatistics stats;
    const std::vector<Detection> detections =
        recognizer.RecognizeFeatures(features_of_frame, frame.image.size(), frame.truth.sequence, &stats);
    row.rest_cpu_ms += ThreadCpuMs() - cpu_features;
    row.total_ms += Ms(start);
    row.matching_ms += stats.matching_ms;
    row.hough_ms += stats.hough_ms;
    row.fitting_ms += stats.ransac_ms + stats.irls_ms;
    row.heuristics_ms += stats.heuristics_ms;
    row.frame_features += static_cast<double>(stats.frame_features);
    evaluation.AddFrame(frame.truth, detections);
  }
  row.counts = evaluation.overall();
  return row;
}

// What a user would write with plain OpenCV (the feature_homography tutorial, per object).
Row RunOpenCvBaseline(const std::vector<cv::Mat>& models, const std::vector<BenchFrame>& frames) {
  cv::Ptr<cv::SIFT> sift = cv::SIFT::create();
  std::vector<std::vector<cv::KeyPoint>> model_keypoints(models.size());
  std::vector<cv::Mat> model_descriptors(models.size());
  Row row;
  row.name = "OpenCV baseline (SIFT + BF ratio 0.8 + findHomography per object)";
  for (size_t i = 0; i < models.size(); ++i) {
    sift->detectAndCompute(models[i], cv::noArray(), model_keypoints[i], model_descriptors[i]);
    row.database_features += model_descriptors[i].rows;
  }
  cv::BFMatcher matcher(cv::NORM_L2);
  const AnnotatedSequence sequence = SequenceOf(frames);
  RecognitionEvaluation evaluation(sequence, row.name);
  for (const BenchFrame& frame : frames) {
    const Clock::time_point start = Clock::now();
    const double cpu_start = ThreadCpuMs();
    std::vector<cv::KeyPoint> keypoints;
    cv::Mat descriptors;
    Clock::time_point stage = Clock::now();
    sift->detectAndCompute(frame.image, cv::noArray(), keypoints, descriptors);
    row.features_ms += Ms(stage);
    const double cpu_features = ThreadCpuMs();
    row.features_cpu_ms += cpu_features - cpu_start;
    row.frame_features += keypoints.size();
    std::vector<Detection> detections;
    for (size_t i = 0; i < models.size(); ++i) {
      stage = Clock::now();
      std::vector<std::vector<cv::DMatch>> knn;
      matcher.knnMatch(model_descriptors[i], descriptors, knn, 2);
      std::vector<cv::Point2f> from, to;
      for (const auto& pair : knn)
        if (pair.size() == 2 && pair[0].distance < 0.8f * pair[1].distance) {
          from.push_back(model_keypoints[i][pair[0].queryIdx].pt);
          to.push_back(keypoints[pair[0].trainIdx].pt);
        }
      row.matching_ms += Ms(stage);
      if (from.size() < 10) continue;  // MIN_MATCH_COUNT of the OpenCV tutorial
      stage = Clock::now();
      cv::Mat inlier_mask;
      const cv::Mat h = cv::findHomography(from, to, cv::RANSAC, 5.0, inlier_mask);
      row.fitting_ms += Ms(stage);
      if (h.empty() || cv::countNonZero(inlier_mask) < 10) continue;
      std::vector<cv::Point2f> corners{{0, 0},
                                       {float(models[i].cols - 1), 0},
                                       {float(models[i].cols - 1), float(models[i].rows - 1)},
                                       {0, float(models[i].rows - 1)}},
          projected;
      cv::perspectiveTransform(corners, projected, h);
      Detection detection;
      detection.object = kObjects[i];
      detection.box = cv::Rect2d(cv::boundingRect(projected)) & cv::Rect2d(0, 0, 640, 480);
      detection.inliers = cv::countNonZero(inlier_mask);
      detection.score = detection.inliers;
      detections.push_back(detection);
    }
    row.total_ms += Ms(start);
    row.rest_cpu_ms += ThreadCpuMs() - cpu_features;
    evaluation.AddFrame(frame.truth, detections);
  }
  row.counts = evaluation.overall();
  return row;
}

void PrintRows(const std::vector<Row>& rows, size_t frames) {
  const double n = static_cast<double>(frames);
  std::printf(
      "\n#### Wall time per frame (ms)\n\n| pipeline | DB features | frame features | features | matching | "
      "Hough | RANSAC+IRLS | heuristics | total excl. features | total | fps | recall | precision |\n");
  std::printf("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n");
  for (const Row& row : rows) {
    const double total = row.total_ms / n;
    std::printf(
        "| %s | %.0f | %.0f | %.1f | %.1f | %.2f | %.2f | %.2f | %.1f | %.1f | %.1f | %.2f | %.2f |\n",
        row.name.c_str(), row.database_features, row.frame_features / n, row.features_ms / n,
        row.matching_ms / n, row.hough_ms / n, row.fitting_ms / n, row.heuristics_ms / n,
        (row.total_ms - row.features_ms) / n, total, 1000.0 / total, row.counts.Recall(),
        row.counts.Precision());
  }
  std::printf(
      "\n#### CPU time per frame (ms; what one free core needs)\n\n| pipeline | features | total excl. "
      "features | total | fps |\n|---|---:|---:|---:|---:|\n");
  for (const Row& row : rows) {
    const double total = (row.features_cpu_ms + row.rest_cpu_ms) / n;
    std::printf("| %s | %.1f | %.1f | %.1f | %.1f |\n", row.name.c_str(), row.features_cpu_ms / n,
                row.rest_cpu_ms / n, total, 1000.0 / total);
  }
}

}  // namespace

int main(int argc, char** argv) {
  int frame_count = 12;
  bool skip_baseline = false, default_malloc = false;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--frames") == 0 && i + 1 < argc)
      frame_count = std::max(1, std::atoi(argv[++i]));
    else if (std::strcmp(argv[i], "--skip-baseline") == 0)
      skip_baseline = true;
    else if (std::strcmp(argv[i], "--default-malloc") == 0)
      default_malloc = true;
    else {
      std::fprintf(stderr,
                   "usage: bench_sift_recognition [--frames N] [--skip-baseline] [--default-malloc]\n");
      return 2;
    }
  }
  if (!default_malloc) robotd::KeepImageBuffersInHeap();
  cv::setNumThreads(1);
  std::vector<cv::Mat> models;
  for (const char* name : kObjects) models.push_back(ResizeLongerSide(ReadPhoto(name), 640));
  const std::vector<BenchFrame> frames = MakeFrames(models, frame_count);
  size_t instances = 0;
  for (const BenchFrame& frame : frames) instances += frame.truth.objects.size();
  std::printf(
      "### SIFT object recognition, 640x480, 30-object database, one core (%zu frames, %zu instances)\n",
      frames.size(), instances);
  std::printf("\nglibc malloc: %s\n",
              default_malloc ? "defaults" : "mmap threshold 64 MB, trim threshold 256 MB");

  std::vector<Row> rows;
  SiftRecognizerOptions exact;
  exact.search.kind = NeighborSearchKind::kExact;
  rows.push_back(RunOurs("ours: default, exact matching", models, frames, exact, 0));
  rows.push_back(
      RunOurs("ours: default (DoG, ratio 0.7, min 3, NMS, IRLS, heuristics)", models, frames, {}, 0));
  rows.push_back(RunOurs("ours: config4 (DoG, ratio 0.8, min 10, NMS, RANSAC+IRLS, heuristics)", models,
                         frames, SiftRecognitionPreset("config4"), 0));
  SiftRecognizerOptions fast;
  fast.search.kd_trees = 2;
  fast.search.checks = 16;
  rows.push_back(RunOurs("ours: fast (default, <= 1000 features per image, kd 2 trees x 16 checks)", models,
                         frames, fast, 1000));
  if (!skip_baseline) rows.push_back(RunOpenCvBaseline(models, frames));
  PrintRows(rows, frames.size());
  if (!skip_baseline) {
    const Row& baseline = rows.back();
    std::printf("\nSpeed ratio baseline / ours (wall, total per frame): ");
    for (size_t i = 0; i + 1 < rows.size(); ++i)
      std::printf("%s%.1fx", i ? ", " : "", baseline.total_ms / rows[i].total_ms);
    std::printf("\nSpeed ratio baseline / ours (wall, excluding features): ");
    for (size_t i = 0; i + 1 < rows.size(); ++i)
      std::printf("%s%.1fx", i ? ", " : "",
                  (baseline.total_ms - baseline.features_ms) / (rows[i].total_ms - rows[i].features_ms));
    std::printf("\nSpeed ratio baseline / ours (CPU, excluding features): ");
    for (size_t i = 0; i + 1 < rows.size(); ++i)
      std::printf("%s%.1fx", i ? ", " : "", baseline.rest_cpu_ms / rows[i].rest_cpu_ms);
    std::printf("\n");
  }
  return 0;
}
