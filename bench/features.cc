// Local-feature benchmark (issue 5): per detector and for M+HA+HE, features per 640x480 image and
// milliseconds per image (median over real photos and over rendered frames, single thread), and
// the repeatability / match correctness on graf1 -> graf3 with its ground-truth homography,
// compared with OpenCV's SIFT defaults. Prints markdown tables. Issue 15 added the DoG speed rows
// (first octave doubled vs not, thread CPU time), the recognition recall of each DoG variant on
// an annotated sequence, and the cost of OpenCV's own threads.
//
//   bench_features [--repeat N]        N detections per image, the fastest kept; default 1
//                  [--dog-only]        only the DoG rows (skips MSER and the covariant detectors)
//                  [--sequence FILE]   also: recall of each DoG variant on a make_sequence sequence
//                  [--contrast-sweep]  with --sequence: also lower DoG contrast thresholds
//                  [--threads]         also: DoG CPU and wall time with OpenCV threads 1 / 2 and
//                                      one or two frames at a time

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <memory>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/features2d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <thread>
#include <vector>

#include "core/heap_settings.h"
#include "core/statistics.h"
#include "perception/evaluation/recognition_evaluation.h"
#include "perception/features/detect_features.h"
#include "perception/matching/descriptor_matching.h"
#include "perception/sift_recognition/sift_frame_recognizer.h"
#include "perception/sift_recognition/sift_presets.h"

namespace {

using robotd::Median;
using robotd::perception::DetectFeatures;
using robotd::perception::FeatureSet;

// clang-format off
const char* kPhotos[] = {"aero1.jpg", "aloeL.jpg", "baboon.jpg", "building.jpg", "fruits.jpg", "home.jpg",
                         "leuvenA.jpg", "messi5.jpg", "starry_night.jpg", "stuff.jpg", "board.jpg",
                         "squirrel_cls.jpg"};
// clang-format on

// Scales to cover 640x480 and crops the centre, so every image has the benchmark's frame size.
cv::Mat To640x480(const cv::Mat& image) {
  const double scale = std::max(640.0 / image.cols, 480.0 / image.rows);
  cv::Mat resized;
  cv::resize(image, resized, cv::Size(), scale, scale, scale < 1 ? cv::INTER_AREA : cv::INTER_LINEAR);
  const int x = (resized.cols - 640) / 2, y = (resized.rows - 480) / 2;
  return resized(cv::Rect(std::max(x, 0), std::max(y, 0), 640, 480)).clone();
}

// A rendered frame: a photo seen on a slanted plane (perspective warp), slightly defocused, with
// sensor noise, as the simulated camera produces.
cv::Mat RenderFrame(const cv::Mat& photo, int seed) {
  cv::RNG rng(static_cast<uint64_t>(seed) * 7919 + 17);
  const std::vector<cv::Point2f> from = {{0, 0}, {639, 0}, {639, 479}, {0, 479}};
  std::vector<cv::Point2f> to;
  for (const cv::Point2f& p : from) {
    to.emplace_back(p.x + rng.uniform(-90.f, 90.f), p.y + rng.uniform(-60.f, 60.f));
  }
  cv::Mat warped;
  cv::warpPerspective(photo, warped, cv::getPerspectiveTransform(from, to), photo.size(), cv::INTER_LINEAR,
                      cv::BORDER_REFLECT);
  cv::GaussianBlur(warped, warped, cv::Size(0, 0), 0.8);
  cv::Mat noise(warped.size(), CV_16SC1);
  rng.fill(noise, cv::RNG::NORMAL, 0, 3);
  cv::Mat noisy;
  warped.convertTo(noisy, CV_16S);
  noisy += noise;
  noisy.convertTo(warped, CV_8U);
  return warped;
}

double Milliseconds(std::chrono::steady_clock::duration d) {
  return std::chrono::duration<double, std::milli>(d).count();
}

// CPU time of the calling thread (the machine is shared: wall time includes other sessions' work).
double ThreadCpuMs() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return t.tv_sec * 1e3 + t.tv_nsec * 1e-6;
}

double ProcessCpuMs() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return t.tv_sec * 1e3 + t.tv_nsec * 1e-6;
}

struct Measured {
  double features = 0;
  double ms = 0;  // thread CPU time
};

struct Variant {
  std::string name;
  std::string combination;
  robotd::perception::FeatureOptions options;
  // Recognition only: the models' features come from these options while the database (and so
  // the frames) says `options`, as when a database file written before a default changed is read.
  std::optional<robotd::perception::FeatureOptions> model_options;
};

Measured MeasureOn(const std::vector<cv::Mat>& images, const Variant& variant, int repeat) {
  std::vector<double> counts, times;
  for (const cv::Mat& image : images) {
    double best = 1e30;
    size_t count = 0;
    for (int r = 0; r < repeat; ++r) {
      const double start = ThreadCpuMs();
      const FeatureSet set = DetectFeatures(image, variant.combination, variant.options);
      best = std::min(best, ThreadCpuMs() - start);
      count = set.size();
    }
    counts.push_back(static_cast<double>(count));
    times.push_back(best);
  }
  return {Median(counts), Median(times)};
}

struct Repeatability {
  int visible = 0;   // features of image 1 projecting inside image 3
  int repeated = 0;  // ... with a detection of image 3 within the tolerance
  int matches = 0;   // ratio-test matches
  int correct = 0;   // ... whose image-3 position is within the tolerance of the projection
};

Repeatability Evaluate(const std::vector<cv::Point2f>& points1, const cv::Mat& descriptors1,
                       const std::vector<cv::Point2f>& points3, const cv::Mat& descriptors3,
                       const cv::Mat& h13, cv::Size size3, float tolerance_px) {
  Repeatability result;
  std::vector<cv::Point2f> projected;
  if (!points1.empty()) cv::perspectiveTransform(points1, projected, h13);
  const float tolerance2 = tolerance_px * tolerance_px;
  for (const cv::Point2f& p : projected) {
    if (p.x < 0 || p.y < 0 || p.x > size3.width - 1 || p.y > size3.height - 1) continue;
    ++result.visible;
    for (const cv::Point2f& q : points3) {
      const cv::Point2f d = p - q;
      if (d.dot(d) <= tolerance2) {
        ++result.repeated;
        break;
      }
    }
  }
  robotd::perception::MatchOptions options;
  options.max_distance_ratio = 0.8f;  // Lowe 2004
  options.mutual = false;
  for (const auto& match : robotd::perception::MatchDescriptors(descriptors1, descriptors3, options)) {
    ++result.matches;
    const cv::Point2f d = projected[match.query] - points3[match.train];
    if (d.dot(d) <= tolerance2) ++result.correct;
  }
  return result;
}

std::vector<cv::Point2f> Positions(const FeatureSet& set) {
  std::vector<cv::Point2f> points;
  for (const auto& f : set.features) points.push_back(f.position);
  return points;
}

// The DoG variants of issue 15, old default first (the same rows in every table).
std::vector<Variant> DogVariants() {
  std::vector<Variant> variants;
  robotd::perception::FeatureOptions doubled;
  doubled.dog.first_octave_scale = 2;
  variants.push_back({"D, first octave -1 (doubled: OpenCV's mode, default)", "D", doubled, {}});
  robotd::perception::FeatureOptions scale15;
  scale15.dog.first_octave_scale = 1.5;
  variants.push_back({"D, first octave scale 1.5", "D", scale15, {}});
  robotd::perception::FeatureOptions single;
  single.dog.first_octave_scale = 1;
  variants.push_back({"D, first octave 0 (no upscaling)", "D", single, {}});
  return variants;
}

// First octave 0 with lower contrast thresholds (more, weaker regions at the larger scales): the
// tuning rows of issue 15, run on a tuning sequence (seed 3), not the reported one.
std::vector<Variant> ContrastSweep() {
  std::vector<Variant> variants;
  for (double contrast : {0.03, 0.02}) {
    for (double scale : {1.0, 1.5}) {
      robotd::perception::FeatureOptions options;
      options.dog.first_octave_scale = scale;
      options.dog.contrast_threshold = contrast;
      char name[96];
      std::snprintf(name, sizeof name, "D, first octave scale %.1f, contrast %.2f", scale, contrast);
      variants.push_back({name, "D", options, {}});
    }
  }
  return variants;
}

// Recall of the default SIFT recognizer (sift_presets "default") with each DoG variant, the
// database trained from the sequence's model images with that variant (as evaluate_recognition
// does), plus the frames' DoG CPU time and feature count.
void RecallOnSequence(const std::string& file, const std::vector<Variant>& variants) {
  using namespace robotd::perception;
  const AnnotatedSequence sequence = ReadAnnotatedSequence(file);
  std::vector<cv::Mat> frames;
  for (const AnnotatedFrame& frame : sequence.frames) {
    frames.push_back(cv::imread(sequence.Resolve(frame.image).string(), cv::IMREAD_GRAYSCALE));
  }
  std::printf("\n## Recognition on %s (%zu frames, preset default, database trained per variant)\n\n",
              file.c_str(), frames.size());
  std::printf(
      "| DoG variant | database features | frame features (mean) | frame DoG CPU ms (mean) | TP | FP | FN | "
      "recall | precision |\n");
  std::printf("|---|---:|---:|---:|---:|---:|---:|---:|---:|\n");
  for (const Variant& variant : variants) {
    auto database = std::make_shared<SiftObjectDatabase>(variant.combination, variant.options);
    for (const SequenceObject& object : sequence.objects) {
      ObjectModel model{object.name, {}};
      for (const std::string& file : object.model_images) {
        const ModelImage image{cv::imread(sequence.Resolve(file).string(), cv::IMREAD_COLOR), {}, {}};
        model.views.push_back(
            MakeObjectView(image, variant.combination, variant.model_options.value_or(variant.options)));
      }
      try {
        database->AddObject(std::move(model));
      } catch (const std::invalid_argument&) {  // an untextured model without features (as the tool)
      }
    }
    double cpu_ms = 0, features = 0;
    for (const cv::Mat& frame : frames) {
      const double start = ThreadCpuMs();
      features += static_cast<double>(DetectFeatures(frame, variant.combination, variant.options).size());
      cpu_ms += ThreadCpuMs() - start;
    }
    SiftFrameRecognizer recognizer(SiftRecognizer(database, SiftRecognitionPreset("default")), variant.name);
    const RecognitionEvaluation evaluation = EvaluateSequence(sequence, recognizer);
    const DetectionCounts& counts = evaluation.overall();
    const double n = std::max<size_t>(1, frames.size());
    std::printf("| %s | %zu | %.0f | %.1f | %zu | %zu | %zu | %.3f | %.3f |\n", variant.name.c_str(),
                database->FeatureCount(), features / n, cpu_ms / n, counts.true_positives,
                counts.false_positives, counts.false_negatives, counts.Recall(), counts.Precision());
    std::fflush(stdout);
  }
}

// DoG on every frame by `workers` threads at once (each takes every `workers`-th frame, `rounds`
// times over), with cv::setNumThreads(opencv_threads): wall and process CPU time per frame.
void ThreadRow(const std::vector<cv::Mat>& frames, const Variant& variant, int opencv_threads, int workers,
               int rounds) {
  cv::setNumThreads(opencv_threads);
  const auto wall_start = std::chrono::steady_clock::now();
  const double cpu_start = ProcessCpuMs();
  std::vector<std::thread> threads;
  for (int w = 0; w < workers; ++w) {
    threads.emplace_back([&, w] {
      for (int r = 0; r < rounds; ++r) {
        for (size_t i = static_cast<size_t>(w); i < frames.size(); i += static_cast<size_t>(workers)) {
          DetectFeatures(frames[i], variant.combination, variant.options);
        }
      }
    });
  }
  for (std::thread& thread : threads) thread.join();
  const double n = static_cast<double>(frames.size()) * rounds;
  std::printf("| %s | %d | %d | %.1f | %.1f |\n", variant.name.c_str(), opencv_threads, workers,
              Milliseconds(std::chrono::steady_clock::now() - wall_start) / n,
              (ProcessCpuMs() - cpu_start) / n);
  std::fflush(stdout);
  cv::setNumThreads(1);
}

}  // namespace

int main(int argc, char** argv) {
  int repeat = 1;
  bool dog_only = false, threads = false, sweep = false;
  std::string sequence;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--repeat") == 0 && i + 1 < argc) repeat = std::max(1, std::atoi(argv[++i]));
    if (std::strcmp(argv[i], "--sequence") == 0 && i + 1 < argc) sequence = argv[++i];
    if (std::strcmp(argv[i], "--dog-only") == 0) dog_only = true;
    if (std::strcmp(argv[i], "--threads") == 0) threads = true;
    if (std::strcmp(argv[i], "--contrast-sweep") == 0) sweep = true;
  }
  // As the daemon does.
  robotd::KeepImageBuffersInHeap();
  cv::setNumThreads(1);
  const std::string data = ROBOTD_OPENCV_DATA_DIR;

  std::vector<cv::Mat> photos, rendered;
  for (const char* name : kPhotos) {
    const cv::Mat image = cv::imread(data + "/" + name, cv::IMREAD_GRAYSCALE);
    if (image.empty()) {
      std::fprintf(stderr, "skipping missing %s/%s\n", data.c_str(), name);
      continue;
    }
    photos.push_back(To640x480(image));
  }
  for (size_t i = 0; i < photos.size() && rendered.size() < 6; i += 2) {
    rendered.push_back(RenderFrame(photos[i], static_cast<int>(i)));
  }
  if (photos.empty()) {
    std::fprintf(stderr, "no photos found in %s (install opencv-doc)\n", data.c_str());
    return 1;
  }

  std::printf("## Detectors on 640x480 frames (single thread, thread CPU ms, median per image)\n\n");
  std::printf(
      "%zu real photos (opencv-doc, scaled/cropped), %zu rendered frames (perspective warp, blur, noise)\n\n",
      photos.size(), rendered.size());
  std::printf("| detector | photos: features | photos: ms | rendered: features | rendered: ms |\n");
  std::printf("|---|---:|---:|---:|---:|\n");
  // Thesis defaults, then the covariant detectors (and MSER's description) on a doubled image.
  std::vector<Variant> variants = DogVariants();
  if (!dog_only) {
    for (const char* combination : {"M", "HA", "HE", "HL", "HEL", "M+HA+HE"}) {
      variants.push_back({combination, combination, {}, {}});
    }
    robotd::perception::FeatureOptions upscaled;
    upscaled.covariant.first_octave = -1;
    for (const char* combination : {"M", "HA", "HE", "M+HA+HE"}) {
      variants.push_back({std::string(combination) + " (first octave -1)", combination, upscaled, {}});
    }
  }
  for (const Variant& variant : variants) {
    const Measured on_photos = MeasureOn(photos, variant, repeat);
    const Measured on_rendered = MeasureOn(rendered, variant, repeat);
    std::printf("| %s | %.0f | %.1f | %.0f | %.1f |\n", variant.name.c_str(), on_photos.features,
                on_photos.ms, on_rendered.features, on_rendered.ms);
    std::fflush(stdout);
  }

  if (threads) {
    std::vector<cv::Mat> frames = photos;
    frames.insert(frames.end(), rendered.begin(), rendered.end());
    std::printf(
        "\n## OpenCV threads (cv::setNumThreads) x frames processed at once, DoG per 640x480 frame\n\n");
    std::printf(
        "| DoG variant | OpenCV threads | frames at once | wall ms per frame | process CPU ms per frame |\n");
    std::printf("|---|---:|---:|---:|---:|\n");
    for (const Variant& variant : DogVariants()) {
      for (const auto& [opencv_threads, workers] :
           std::vector<std::pair<int, int>>{{1, 1}, {2, 1}, {1, 2}, {2, 2}}) {
        ThreadRow(frames, variant, opencv_threads, workers, repeat);
      }
    }
  }
  if (!sequence.empty()) {
    std::vector<Variant> dog = DogVariants();
    Variant old_database = dog.back();
    old_database.name = "D, first octave 0 frames, database features from first octave -1";
    old_database.model_options = dog.front().options;
    dog.push_back(old_database);
    if (sweep) {
      const std::vector<Variant> more = ContrastSweep();
      dog.insert(dog.end(), more.begin(), more.end());
    }
    RecallOnSequence(sequence, dog);
  }

  const cv::Mat graf1 = cv::imread(data + "/graf1.png", cv::IMREAD_GRAYSCALE);
  const cv::Mat graf3 = cv::imread(data + "/graf3.png", cv::IMREAD_GRAYSCALE);
  cv::FileStorage storage(data + "/H1to3p.xml", cv::FileStorage::READ);
  cv::Mat h13;
  if (storage.isOpened()) storage["H13"] >> h13;
  if (graf1.empty() || graf3.empty() || h13.empty()) {
    std::fprintf(stderr, "graf1/graf3/H1to3p.xml missing; repeatability skipped\n");
    return 0;
  }
  constexpr float kTolerancePx = 2.5f;
  std::printf("\n## Repeatability graf1 -> graf3 (ground-truth homography H1to3p, tolerance %.1f px)\n\n",
              kTolerancePx);
  std::printf(
      "| detector | features 1 / 3 | visible in 3 | repeated | repeatability | ratio-0.8 matches | correct | "
      "correct share |\n");
  std::printf("|---|---:|---:|---:|---:|---:|---:|---:|\n");
  auto print_row = [&](const std::string& name, size_t n1, size_t n3, const Repeatability& r) {
    std::printf("| %s | %zu / %zu | %d | %d | %.1f%% | %d | %d | %.1f%% |\n", name.c_str(), n1, n3, r.visible,
                r.repeated, r.visible ? 100.0 * r.repeated / r.visible : 0.0, r.matches, r.correct,
                r.matches ? 100.0 * r.correct / r.matches : 0.0);
    std::fflush(stdout);
  };
  for (const Variant& variant : variants) {
    const FeatureSet set1 = DetectFeatures(graf1, variant.combination, variant.options);
    const FeatureSet set3 = DetectFeatures(graf3, variant.combination, variant.options);
    print_row(variant.name, set1.size(), set3.size(),
              Evaluate(Positions(set1), set1.descriptors, Positions(set3), set3.descriptors, h13,
                       graf3.size(), kTolerancePx));
  }
  // Reference: OpenCV SIFT with its defaults, descriptors as OpenCV returns them.
  cv::Ptr<cv::SIFT> sift = cv::SIFT::create();
  std::vector<cv::KeyPoint> k1, k3;
  cv::Mat d1, d3;
  sift->detectAndCompute(graf1, cv::noArray(), k1, d1);
  sift->detectAndCompute(graf3, cv::noArray(), k3, d3);
  std::vector<cv::Point2f> p1, p3;
  cv::KeyPoint::convert(k1, p1);
  cv::KeyPoint::convert(k3, p3);
  print_row("OpenCV SIFT defaults", k1.size(), k3.size(),
            Evaluate(p1, d1, p3, d3, h13, graf3.size(), kTolerancePx));
  return 0;
}
