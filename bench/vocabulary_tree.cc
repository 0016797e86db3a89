// bench_vocabulary_tree: the figures of the vocabulary-tree issue (thesis ch. 6), as tables.
//   1. query time against 10,000 documents, inverted files vs brute force, float vs uint8
//      signatures (memory and recall@1 beside), in the same run (thesis Tables 6.1, 6.3);
//   2. load time of a 1M-word tree (k = 10, L = 6);
//   3. on synthetic cluttered 640 x 480 scenes made from opencv-doc photographs: windows per second
//      with integral images vs direct counting, floodcanny ms per frame, and recall / false
//      positives per image for sliding windows and floodcanny, with and without the delta filter
//      and NMS.
// Usage: bench_vocabulary_tree [--quick]   (--quick: 2,000 documents, 2 scenes)
#include "perception/vocabulary_tree/vocabulary_tree.h"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <map>
#include <numeric>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "core/clock.h"
#include "perception/features/detect_features.h"
#include "perception/vocabulary_tree/descriptor_encoding.h"
#include "perception/vocabulary_tree/floodcanny.h"
#include "perception/vocabulary_tree/non_maxima_suppression.h"
#include "perception/vocabulary_tree/vocabulary_database.h"
#include "perception/vocabulary_tree/vocabulary_tree_detector.h"
#include "perception/vocabulary_tree/vocabulary_tree_training.h"
#include "perception/vocabulary_tree/word_integral_images.h"

using namespace robotd::perception;
using robotd::MillisecondsSince;
namespace fs = std::filesystem;

namespace {

// Process CPU time: for the single-threaded parts it is what the wall time would be on an idle
// machine (the bench machine is often shared).
double CpuMillisecondsSince(std::clock_t start) {
  return 1000.0 * static_cast<double>(std::clock() - start) / CLOCKS_PER_SEC;
}

// ---------------------------------------------------------------- 1. query time vs documents
cv::Mat RandomCenters(int count, std::mt19937_64& rng) {
  std::uniform_real_distribution<float> value(20, 235);
  cv::Mat centers(count, 128, CV_32F);
  for (int i = 0; i < count; ++i) {
    for (int j = 0; j < 128; ++j) centers.at<float>(i, j) = value(rng);
  }
  return centers;
}

cv::Mat Draw(const cv::Mat& centers, const std::vector<int>& clusters, int per_cluster, double noise,
             std::mt19937_64& rng) {
  std::normal_distribution<float> gaussian(0, static_cast<float>(noise));
  cv::Mat out(static_cast<int>(clusters.size()) * per_cluster, 128, CV_8U);
  int row = 0;
  for (int c : clusters) {
    for (int i = 0; i < per_cluster; ++i, ++row) {
      for (int j = 0; j < 128; ++j)
        out.at<uint8_t>(row, j) = cv::saturate_cast<uint8_t>(centers.at<float>(c, j) + gaussian(rng));
    }
  }
  return out;
}

void QueryTimeTable(int documents) {
  std::mt19937_64 rng(2024);
  constexpr int kClusters = 3000;
  const cv::Mat centers = RandomCenters(kClusters, rng);
  std::vector<int> all(kClusters);
  std::iota(all.begin(), all.end(), 0);
  VocabularyTrainingOptions training;
  training.shape = {10, 4};
  training.num_threads = 2;
  auto start = std::chrono::steady_clock::now();
  auto tree =
      std::make_shared<VocabularyTree>(TrainVocabularyTree(Draw(centers, all, 20, 10.0, rng), training));
  const double train_ms = MillisecondsSince(start);

  // Each document mixes 25 clusters x 4 descriptors (100 features). A query is a harder view of
  // one document: 15 of its clusters redrawn with more noise plus 10 clusters of clutter, so
  // recall@1 shows what the signature storage and the norm cost.
  std::vector<std::vector<int>> mixtures(documents);
  for (auto& mixture : mixtures) {
    for (int i = 0; i < 25; ++i) mixture.push_back(static_cast<int>(rng() % kClusters));
  }
  start = std::chrono::steady_clock::now();
  std::vector<WordHistogram> histograms;
  VocabularyDatabase words_only(tree);
  for (const auto& mixture : mixtures)
    histograms.push_back(words_only.CountWords(Draw(centers, mixture, 4, 10.0, rng)));
  const double quantize_ms = MillisecondsSince(start);
  constexpr int kQueries = 200;
  std::vector<WordHistogram> queries;
  std::vector<uint32_t> truth;
  start = std::chrono::steady_clock::now();
  for (int q = 0; q < kQueries; ++q) {
    const uint32_t d = static_cast<uint32_t>(rng() % documents);
    truth.push_back(d);
    std::vector<int> view(mixtures[d].begin(), mixtures[d].begin() + 15);
    for (int i = 0; i < 10; ++i) view.push_back(static_cast<int>(rng() % kClusters));
    queries.push_back(words_only.CountWords(Draw(centers, view, 4, 18.0, rng)));
  }
  const double query_quantize_ms = MillisecondsSince(start) / kQueries;

  std::printf(
      "\n## 1. Query time against %d documents (tree 10 x 4 = %zu nodes, trained in %.1f s; "
      "documents quantized in %.1f s)\n",
      documents, tree->node_count(), train_ms / 1000, quantize_ms / 1000);
  std::printf("Quantizing one query (100 descriptors) takes %.3f ms and is not included below.\n\n",
              query_quantize_ms);
  std::printf(
      "| signatures | norm | scoring | ms/query (wall) | ms/query (CPU) | recall@1 | signature MB | inverted "
      "files MB |\n");
  std::printf("|---|---|---|---|---|---|---|---|\n");
  struct Variant {
    SignatureStorage storage;
    SignatureNorm norm;
  };
  for (const Variant variant : {Variant{SignatureStorage::kFloat32, SignatureNorm::kL1},
                                Variant{SignatureStorage::kUint8, SignatureNorm::kL1},
                                Variant{SignatureStorage::kFloat32, SignatureNorm::kL2},
                                Variant{SignatureStorage::kUint8, SignatureNorm::kL2}}) {
    VocabularyDatabase database(tree, {SignatureWords::kAllNodes, variant.norm, variant.storage});
    for (uint32_t d = 0; d < histograms.size(); ++d)
      database.AddDocument(histograms[d], "d" + std::to_string(d % 100));
    database.Build();
    for (const ScoringMethod method : {ScoringMethod::kInvertedFiles, ScoringMethod::kBruteForce}) {
      const int count = method == ScoringMethod::kBruteForce ? kQueries / 4 : kQueries;
      int correct = 0;
      start = std::chrono::steady_clock::now();
      const std::clock_t cpu_start = std::clock();
      for (int q = 0; q < count; ++q) {
        const auto results = database.Query(queries[q], 5, method);
        correct += !results.empty() && results[0].document == truth[q];
      }
      const double ms = MillisecondsSince(start) / count;
      const double cpu_ms = CpuMillisecondsSince(cpu_start) / count;
      const DatabaseMemory memory = database.memory();
      std::printf("| %s | %s | %s | %.3f | %.3f | %.3f | %.2f | %.2f |\n",
                  variant.storage == SignatureStorage::kUint8 ? "uint8" : "float32",
                  variant.norm == SignatureNorm::kL1 ? "L1" : "L2",
                  method == ScoringMethod::kInvertedFiles ? "inverted files" : "brute force", ms, cpu_ms,
                  static_cast<double>(correct) / count, memory.signatures_bytes / 1e6,
                  memory.inverted_files_bytes / 1e6);
    }
  }
}

// ---------------------------------------------------------------- 2. 1M-word tree load time
void LoadTimeTable() {
  // A complete 10 x 6 tree: 10^6 leaves, 1,111,111 nodes. The centres are random bytes: load
  // time depends on the size only.
  const int k = 10, depth = 6;
  size_t nodes = 1, level_nodes = 1;
  for (int l = 0; l < depth; ++l) nodes += (level_nodes *= k);
  std::vector<uint32_t> first_child(nodes, 0);
  std::vector<uint16_t> child_count(nodes, 0);
  const size_t internal = nodes - level_nodes;
  for (size_t n = 0; n < internal; ++n) {
    first_child[n] = static_cast<uint32_t>(1 + n * k);
    child_count[n] = k;
  }
  std::vector<uint8_t> centers(nodes * 128);
  std::mt19937_64 rng(7);
  for (size_t i = 0; i < centers.size(); i += 8) {
    const uint64_t bits = rng();
    std::memcpy(&centers[i], &bits, 8);
  }
  auto start = std::chrono::steady_clock::now();
  const VocabularyTree tree =
      VocabularyTree::FromNodes({k, depth}, first_child, child_count, std::move(centers));
  const double build_ms = MillisecondsSince(start);
  const fs::path path =
      fs::temp_directory_path() / ("robotd-bench-vtree-" + std::to_string(::getpid()) + ".bin");
  start = std::chrono::steady_clock::now();
  tree.Write(path);
  const double write_ms = MillisecondsSince(start);
  std::vector<double> loads, load_cpu;
  size_t leaves = 0;
  for (int trial = 0; trial < 3; ++trial) {
    start = std::chrono::steady_clock::now();
    const std::clock_t cpu_start = std::clock();
    const VocabularyTree loaded = VocabularyTree::Read(path);
    load_cpu.push_back(1000.0 * static_cast<double>(std::clock() - cpu_start) / CLOCKS_PER_SEC);
    loads.push_back(MillisecondsSince(start));
    leaves = loaded.leaf_count();
  }
  // Quantization on the big tree: 60 comparisons per descriptor.
  cv::Mat queries(2000, 128, CV_8U);
  cv::randu(queries, 0, 256);
  start = std::chrono::steady_clock::now();
  const auto words = tree.QuantizeToLeaves(queries);
  const double quantize_us = MillisecondsSince(start) * 1000 / queries.rows;
  std::printf("\n## 2. Tree persistence (complete 10 x 6 tree, %zu leaves, %zu nodes, uint8 centres)\n\n",
              leaves, tree.node_count());
  std::printf(
      "| file MB | memory MB | write ms (with fsync) | load ms, wall (3 runs, warm page cache) | load ms, "
      "CPU | "
      "in-memory build ms | quantize us/descriptor |\n|---|---|---|---|---|---|---|\n");
  std::printf("| %.1f | %.1f | %.0f | %.0f / %.0f / %.0f | %.0f / %.0f / %.0f | %.0f | %.2f |\n",
              fs::file_size(path) / 1e6, tree.MemoryBytes() / 1e6, write_ms, loads[0], loads[1], loads[2],
              load_cpu[0], load_cpu[1], load_cpu[2], build_ms, quantize_us);
  fs::remove(path);
  (void)words;
}

// ---------------------------------------------------------------- 3. detection in scenes
struct SceneObject {
  std::string name;
  cv::Mat image;
};
struct Scene {
  cv::Mat image;
  std::vector<std::pair<std::string, cv::Rect>> truth;
};
struct FrameFeatures {
  std::vector<cv::Point2f> positions;
  cv::Mat descriptors;  // CV_8U
};

FrameFeatures Features(const cv::Mat& image) {
  const FeatureSet set = DetectFeatures(image, "D");
  FrameFeatures frame;
  for (const Feature& f : set.features) frame.positions.push_back(f.position);
  frame.descriptors = SiftDescriptorsToBytes(set.descriptors);
  return frame;
}

// The object rotated by `angle_deg` and scaled to `side` px on its longer side, on a mid-grey canvas
// just large enough; returns also the mask of object pixels.
cv::Mat View(const cv::Mat& object, double side, double angle_deg, cv::Mat* mask) {
  const double scale = side / std::max(object.cols, object.rows);
  const cv::Point2f centre(object.cols / 2.0f, object.rows / 2.0f);
  cv::Matx23d m = cv::getRotationMatrix2D(centre, angle_deg, scale);
  double min_x = 1e9, min_y = 1e9, max_x = -1e9, max_y = -1e9;
  for (const cv::Point2d corner : {cv::Point2d(0, 0), cv::Point2d(object.cols, 0),
                                   cv::Point2d(object.cols, object.rows), cv::Point2d(0, object.rows)}) {
    const double x = m(0, 0) * corner.x + m(0, 1) * corner.y + m(0, 2);
    const double y = m(1, 0) * corner.x + m(1, 1) * corner.y + m(1, 2);
    min_x = std::min(min_x, x), max_x = std::max(max_x, x), min_y = std::min(min_y, y),
    max_y = std::max(max_y, y);
  }
  m(0, 2) -= min_x;
  m(1, 2) -= min_y;
  const cv::Size size(cvCeil(max_x - min_x), cvCeil(max_y - min_y));
  cv::Mat view;
  cv::warpAffine(object, view, m, size, cv::INTER_AREA, cv::BORDER_CONSTANT, cv::Scalar::all(128));
  if (mask != nullptr) {
    cv::warpAffine(cv::Mat(object.size(), CV_8U, cv::Scalar(255)), *mask, m, size, cv::INTER_NEAREST);
  }
  return view;
}

cv::Mat CropResized(const cv::Mat& image, cv::Size size, std::mt19937_64& rng) {
  const double scale =
      std::max(static_cast<double>(size.width) / image.cols, static_cast<double>(size.height) / image.rows);
  cv::Mat resized;
  cv::resize(image, resized, cv::Size(), std::max(1.0, scale) * 1.05, std::max(1.0, scale) * 1.05,
             cv::INTER_AREA);
  const int x = static_cast<int>(rng() % (resized.cols - size.width + 1));
  const int y = static_cast<int>(rng() % (resized.rows - size.height + 1));
  return resized(cv::Rect(x, y, size.width, size.height)).clone();
}

Scene MakeScene(const cv::Mat& background, const std::vector<SceneObject>& objects, std::mt19937_64& rng) {
  Scene scene;
  scene.image = CropResized(background, {640, 480}, rng);
  std::vector<int> order(objects.size());
  std::iota(order.begin(), order.end(), 0);
  std::shuffle(order.begin(), order.end(), rng);
  std::uniform_real_distribution<double> side(140, 210), angle(-15, 15), gain(0.8, 1.2);
  for (int i = 0; i < 3 && i < static_cast<int>(order.size()); ++i) {
    cv::Mat mask;
    cv::Mat view = View(objects[order[i]].image, side(rng), angle(rng), &mask);
    view.convertTo(view, -1, gain(rng), 0);
    for (int attempt = 0; attempt < 50; ++attempt) {
      const cv::Rect box(static_cast<int>(rng() % (640 - view.cols)),
                         static_cast<int>(rng() % (480 - view.rows)), view.cols, view.rows);
      const bool free = std::none_of(scene.truth.begin(), scene.truth.end(),
                                     [&](const auto& t) { return (t.second & box).area() > 0; });
      if (!free) continue;
      view.copyTo(scene.image(box), mask);
      scene.truth.emplace_back(objects[order[i]].name, box);
      break;
    }
  }
  return scene;
}

struct Score {
  int found = 0;
  int objects = 0;
  int false_positives = 0;
  int images = 0;
};
void Evaluate(const std::vector<Detection>& detections, const Scene& scene, Score& score) {
  ++score.images;
  score.objects += static_cast<int>(scene.truth.size());
  for (const auto& [name, box] : scene.truth) {
    score.found += std::any_of(detections.begin(), detections.end(), [&](const Detection& d) {
      return d.object == name && BoxOverlap(d.box, box) >= 0.5;  // eq. 5.3
    });
  }
  for (const Detection& d : detections) {
    score.false_positives += std::none_of(scene.truth.begin(), scene.truth.end(), [&](const auto& t) {
      return d.object == t.first && BoxOverlap(d.box, t.second) >= 0.5;
    });
  }
}

void SceneTables(int scene_count) {
  const fs::path data = ROBOTD_OPENCV_DATA_DIR;
  const std::vector<std::string> object_files{"box.png",          "graf1.png",  "butterfly.jpg",
                                              "starry_night.jpg", "baboon.jpg", "orange.jpg"};
  const std::vector<std::string> clutter_train{"building.jpg", "home.jpg", "fruits.jpg", "board.jpg"};
  const std::vector<std::string> clutter_test{"aero1.jpg", "messi5.jpg", "stuff.jpg", "leuvenA.jpg",
                                              "squirrel_cls.jpg"};
  std::vector<SceneObject> objects;
  for (const auto& file : object_files) {
    cv::Mat image = cv::imread((data / file).string(), cv::IMREAD_GRAYSCALE);
    if (!image.empty()) objects.push_back({fs::path(file).stem().string(), image});
  }
  auto load_all = [&](const std::vector<std::string>& files) {
    std::vector<cv::Mat> images;
    for (const auto& file : files) {
      cv::Mat image = cv::imread((data / file).string(), cv::IMREAD_GRAYSCALE);
      if (!image.empty()) images.push_back(image);
    }
    return images;
  };
  const std::vector<cv::Mat> train_backgrounds = load_all(clutter_train);
  const std::vector<cv::Mat> test_backgrounds = load_all(clutter_test);
  if (objects.size() < 3 || train_backgrounds.empty() || test_backgrounds.empty()) {
    std::printf("\n## 3. skipped: opencv-doc photographs not found in %s\n", data.c_str());
    return;
  }

  // Training documents: 8 views per object (4 sizes x 2 rotations) and 24 clutter crops.
  std::mt19937_64 rng(99);
  struct Document {
    cv::Mat descriptors;
    std::string label;
  };
  std::vector<Document> documents;
  auto start = std::chrono::steady_clock::now();
  for (const SceneObject& object : objects) {
    for (double side : {150.0, 190.0, 240.0, 300.0}) {
      for (double angle : {-8.0, 8.0})
        documents.push_back({Features(View(object.image, side, angle, nullptr)).descriptors, object.name});
    }
  }
  for (int i = 0; i < 24; ++i) {
    const cv::Mat& background = train_backgrounds[i % train_backgrounds.size()];
    const int side = 140 + static_cast<int>(rng() % 81);
    documents.push_back({Features(CropResized(background, {side, side}, rng)).descriptors, "background"});
  }
  std::vector<cv::Mat> all;
  for (const Document& d : documents) all.push_back(d.descriptors);
  cv::Mat training;
  cv::vconcat(all, training);
  const double features_ms = MillisecondsSince(start);
  VocabularyTrainingOptions training_options;
  training_options.shape = {9, 4};  // thesis 6.2.1 selected configuration
  training_options.num_threads = 2;
  start = std::chrono::steady_clock::now();
  auto tree = std::make_shared<VocabularyTree>(TrainVocabularyTree(training, training_options));
  const double train_ms = MillisecondsSince(start);
  auto database = std::make_shared<VocabularyDatabase>(tree);
  for (const Document& d : documents) database->AddDocument(d.descriptors, d.label);
  database->Build();

  std::vector<Scene> scenes;
  std::vector<FrameFeatures> frames;
  for (int s = 0; s < scene_count; ++s) {
    scenes.push_back(MakeScene(test_backgrounds[s % test_backgrounds.size()], objects, rng));
    frames.push_back(Features(scenes.back().image));
  }
  size_t frame_features = 0;
  for (const auto& f : frames) frame_features += f.positions.size();
  std::printf("\n## 3. Detection on %d synthetic cluttered 640 x 480 scenes\n", scene_count);
  std::printf(
      "%zu objects from opencv-doc photos (%zu training views each), %d clutter documents; %zu training "
      "descriptors (DoG + SIFT, %.1f s); tree 9 x 4 with %zu leaves trained in %.1f s; %.0f features per "
      "scene. Each scene: a held-out photo with 3 pasted objects, 140-210 px, rotated up to 15 deg, gain "
      "0.8-1.2.\n",
      objects.size(), documents.size() / objects.size() > 0 ? size_t{8} : size_t{0}, 24,
      static_cast<size_t>(training.rows), features_ms / 1000, tree->leaf_count(), train_ms / 1000,
      static_cast<double>(frame_features) / scene_count);

  // 3a. Window histograms: integral images (eq. 6.6) vs direct counting, and the whole detector.
  VocabularyTreeDetectorOptions sliding;
  sliding.windows = WindowSource::kSlidingWindows;
  const std::vector<cv::Rect> windows = SlidingWindows({640, 480}, sliding.sliding);
  double integral_ms = 0, direct_ms = 0, build_ms = 0, integral_cpu = 0, direct_cpu = 0;
  size_t histogram_windows = 0;
  for (const FrameFeatures& frame : frames) {
    const FrameWords words = QuantizeFrame(*database, frame.positions, frame.descriptors);
    start = std::chrono::steady_clock::now();
    const WordIntegralImages integral(words, {640, 480}, sliding.sliding.step_px);
    build_ms += MillisecondsSince(start);
    size_t checksum = 0;
    start = std::chrono::steady_clock::now();
    std::clock_t cpu_start = std::clock();
    for (const cv::Rect& w : windows) checksum += integral.Count(w).size();
    integral_ms += MillisecondsSince(start);
    integral_cpu += CpuMillisecondsSince(cpu_start);
    start = std::chrono::steady_clock::now();
    cpu_start = std::clock();
    for (const cv::Rect& w : windows) checksum -= CountWordsInWindow(words, w).size();
    direct_ms += MillisecondsSince(start);
    direct_cpu += CpuMillisecondsSince(cpu_start);
    if (checksum != 0) std::printf("integral and direct histograms differ!\n");
    histogram_windows += windows.size();
  }
  std::map<std::string, double> detect_ms, detect_cpu;
  std::map<std::string, size_t> evaluated;
  std::map<std::string, Score> scores;
  for (const bool use_integral : {true, false}) {
    for (const bool ratio : {false, true}) {
      if (!use_integral && !ratio) continue;  // one direct-counting run is enough for the timing
      VocabularyTreeDetectorOptions options = sliding;
      options.use_integral_images = use_integral;
      options.use_ratio_filter = ratio;
      const VocabularyTreeDetector detector(database, options);
      const std::string key = std::string(use_integral ? "integral" : "direct") + (ratio ? "+delta" : "");
      for (size_t s = 0; s < scenes.size(); ++s) {
        DetectionStatistics stats;
        start = std::chrono::steady_clock::now();
        const std::clock_t cpu_start = std::clock();
        const auto detections =
            detector.Detect(scenes[s].image, frames[s].positions, frames[s].descriptors, s, &stats);
        detect_ms[key] += MillisecondsSince(start);
        detect_cpu[key] += CpuMillisecondsSince(cpu_start);
        evaluated[key] += stats.windows_evaluated;
        if (use_integral) {
          Evaluate(detections, scenes[s], scores[std::string("sliding") + (ratio ? " + delta 0.8" : "")]);
          Evaluate(SuppressNonMaxima(detections), scenes[s],
                   scores[std::string("sliding") + (ratio ? " + delta 0.8" : "") + " + NMS"]);
        }
      }
    }
  }
  std::printf("\n### 3a. Sliding windows (%zu windows per frame, step 20 px, sides 140-220 px)\n\n",
              windows.size());
  std::printf(
      "| counting | histograms only: windows/s, wall (CPU) | integral image build ms/frame | whole detector: "
      "windows evaluated/s, wall (CPU) | detector ms/frame, wall (CPU) |\n|---|---|---|---|---|\n");
  std::printf("| integral images (eq. 6.6) | %.0f (%.0f) | %.2f | %.0f (%.0f) | %.0f (%.0f) |\n",
              histogram_windows / (integral_ms / 1000), histogram_windows / (integral_cpu / 1000),
              build_ms / scenes.size(), evaluated["integral+delta"] / (detect_ms["integral+delta"] / 1000),
              evaluated["integral+delta"] / (detect_cpu["integral+delta"] / 1000),
              detect_ms["integral+delta"] / scenes.size(), detect_cpu["integral+delta"] / scenes.size());
  std::printf("| direct counting | %.0f (%.0f) | - | %.0f (%.0f) | %.0f (%.0f) |\n",
              histogram_windows / (direct_ms / 1000), histogram_windows / (direct_cpu / 1000),
              evaluated["direct+delta"] / (detect_ms["direct+delta"] / 1000),
              evaluated["direct+delta"] / (detect_cpu["direct+delta"] / 1000),
              detect_ms["direct+delta"] / scenes.size(), detect_cpu["direct+delta"] / scenes.size());

  // 3b. floodcanny time per frame (segmentation + windows), then its detections.
  FloodCannyOptions flood;
  double flood_ms = 0, flood_cpu = 0;
  size_t regions = 0, flood_windows = 0;
  constexpr int kRepeats = 10;
  for (int r = 0; r < kRepeats; ++r) {
    for (const Scene& scene : scenes) {
      start = std::chrono::steady_clock::now();
      const std::clock_t cpu_start = std::clock();
      const FloodCannySegmentation segmentation = SegmentFloodCanny(scene.image, flood);
      const auto proposed = FloodCannyWindows(segmentation, scene.image.size(), flood);
      flood_ms += MillisecondsSince(start);
      flood_cpu += CpuMillisecondsSince(cpu_start);
      regions += segmentation.regions.size();
      flood_windows += proposed.size();
    }
  }
  const double frames_timed = static_cast<double>(kRepeats * scenes.size());
  for (const bool ratio : {false, true}) {
    VocabularyTreeDetectorOptions options;
    options.windows = WindowSource::kFloodCanny;
    options.use_ratio_filter = ratio;
    const VocabularyTreeDetector detector(database, options);
    for (size_t s = 0; s < scenes.size(); ++s) {
      start = std::chrono::steady_clock::now();
      const auto detections = detector.Detect(scenes[s].image, frames[s].positions, frames[s].descriptors, s);
      detect_ms[ratio ? "flood+delta" : "flood"] += MillisecondsSince(start);
      Evaluate(detections, scenes[s], scores[std::string("floodcanny") + (ratio ? " + delta 0.8" : "")]);
      Evaluate(SuppressNonMaxima(detections), scenes[s],
               scores[std::string("floodcanny") + (ratio ? " + delta 0.8" : "") + " + NMS"]);
    }
  }
  // How many objects have at least one proposed window overlapping them by eq. 5.3 at all: the
  // recall ceiling of the proposals, whatever the classifier does.
  struct FloodVariant {
    const char* name;
    double blur, low, high;
  };
  std::printf("\n### 3b. floodcanny proposals: objects with a window of overlap >= 0.5 (recall ceiling)\n\n");
  std::printf("| blur sigma | Canny low/high | regions/frame | ceiling |\n|---|---|---|---|\n");
  for (const FloodVariant v :
       {FloodVariant{"default", flood.blur_sigma_px, flood.canny_low, flood.canny_high},
        FloodVariant{"smoother", 2.0, 80, 200}, FloodVariant{"smoothest", 3.0, 100, 250}}) {
    FloodCannyOptions o = flood;
    o.blur_sigma_px = v.blur;
    o.canny_low = v.low;
    o.canny_high = v.high;
    int covered = 0, total = 0;
    size_t region_count = 0;
    for (const Scene& scene : scenes) {
      const auto segmentation = SegmentFloodCanny(scene.image, o);
      region_count += segmentation.regions.size();
      const auto proposed = FloodCannyWindows(segmentation, scene.image.size(), o);
      for (const auto& t : scene.truth) {
        ++total;
        covered += std::any_of(proposed.begin(), proposed.end(),
                               [&](const cv::Rect& w) { return BoxOverlap(w, t.second) >= 0.5; });
      }
    }
    std::printf("| %.1f | %.0f/%.0f | %.1f | %d/%d |\n", v.blur, v.low, v.high,
                static_cast<double>(region_count) / scenes.size(), covered, total);
  }
  std::printf(
      "\n### 3b. floodcanny (Canny + edge-bounded flood fill, regions >= 900 px, 5 windows each)\n\n");
  std::printf(
      "| segmentation + windows ms/frame, wall (CPU) | regions/frame | windows/frame | whole detector "
      "ms/frame (wall) |\n|---|---|---|---|\n");
  std::printf("| %.2f (%.2f) | %.1f | %.1f | %.1f |\n", flood_ms / frames_timed, flood_cpu / frames_timed,
              regions / frames_timed, flood_windows / frames_timed, detect_ms["flood+delta"] / scenes.size());

  // 3d. Segmented recognition (thesis Tables 6.1, 6.2): the ground-truth box of every object in
  // these and more scenes is classified directly (1-NN, as the thesis found best on segmented
  // images), for float / uint8 signatures and L1 / L2 norms on the same tree.
  {
    std::vector<Scene> extra = scenes;
    std::vector<FrameFeatures> extra_frames = frames;
    for (int s = 0; s < 15; ++s) {
      extra.push_back(MakeScene(test_backgrounds[(s + 1) % test_backgrounds.size()], objects, rng));
      extra_frames.push_back(Features(extra.back().image));
    }
    size_t object_count = 0;
    for (const Scene& scene : extra) object_count += scene.truth.size();
    std::printf("\n### 3d. Segmented recognition: each object's true box classified (1-NN), %zu objects\n\n",
                object_count);
    std::printf("| signatures | norm | accuracy | ms/query (CPU) | signature + inverted files KB |\n|---|---|---|---|---|\n");
    for (const SignatureStorage storage : {SignatureStorage::kFloat32, SignatureStorage::kUint8}) {
      for (const SignatureNorm norm : {SignatureNorm::kL1, SignatureNorm::kL2}) {
        VocabularyDatabase variant(tree, VocabularyDatabaseOptions{SignatureWords::kAllNodes, norm, storage});
        for (const Document& d : documents) variant.AddDocument(d.descriptors, d.label);
        variant.Build();
        int correct = 0, total = 0;
        double cpu_ms = 0;
        for (size_t s = 0; s < extra.size(); ++s) {
          const FrameWords words = QuantizeFrame(variant, extra_frames[s].positions, extra_frames[s].descriptors);
          for (const auto& [name, box] : extra[s].truth) {
            const WordHistogram histogram = CountWordsInWindow(words, box);
            const std::clock_t cpu_start = std::clock();
            const auto ranked = variant.Query(histogram, 1);
            cpu_ms += CpuMillisecondsSince(cpu_start);
            ++total;
            correct += !ranked.empty() && variant.label_of(ranked[0].document) == name;
          }
        }
        const DatabaseMemory memory = variant.memory();
        std::printf("| %s | %s | %.2f (%d/%d) | %.3f | %.0f |\n", storage == SignatureStorage::kUint8 ? "uint8" : "float32",
                    norm == SignatureNorm::kL1 ? "L1" : "L2", static_cast<double>(correct) / std::max(1, total), correct,
                    total, cpu_ms / std::max(1, total), (memory.signatures_bytes + memory.inverted_files_bytes) / 1e3);
      }
    }
  }

  std::printf(
      "\n### 3c. Recall and false positives per image (k = 5 NN, min 10 features per window, eq. 5.3 overlap "
      ">= 0.5)\n\n");
  std::printf("| windows | recall | false positives / image |\n|---|---|---|\n");
  for (const auto& [name, score] : scores) {
    std::printf("| %s | %.2f (%d/%d) | %.1f |\n", name.c_str(),
                static_cast<double>(score.found) / std::max(1, score.objects), score.found, score.objects,
                static_cast<double>(score.false_positives) / std::max(1, score.images));
  }
}

}  // namespace

int main(int argc, char** argv) {
  const bool quick = argc > 1 && std::string(argv[1]) == "--quick";
  std::printf("# bench_vocabulary_tree%s\n", quick ? " --quick" : "");
  std::ifstream loadavg("/proc/loadavg");
  std::string load_1min;
  loadavg >> load_1min;
  std::printf("Machine: %u hardware threads, 1-minute load average %s at start (wall times scale with it).\n",
              std::thread::hardware_concurrency(), load_1min.c_str());
  QueryTimeTable(quick ? 2000 : 10000);
  LoadTimeTable();
  SceneTables(quick ? 2 : 5);
  return 0;
}
