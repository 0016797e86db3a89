// Object recognition on real photographs of planar scenes (issue 18): how many objects each
// detector combination finds under real and synthetic viewpoint changes, and how far the reported
// outline's corners land from the ground truth: our outline (homography refined after the affine
// stage, or the affine when the refinement declines), the affine outline of the same detection,
// and plain OpenCV findHomography (RANSAC, 3 px) on the same matches, all in the same run. A
// second table gives the real pair's corner error for OpenCV's estimators at other thresholds
// (RANSAC 1.5-5 px, LMEDS, USAC_MAGSAC) on the same matches: how far the estimator alone moves it.
// A third compares the real pair's outlines with a reference that uses no feature (photometric
// alignment, PhotometricReference), checked first against the exact truth of the synthetic slants.
//
// Sets (12 opencv-doc photos in the database at 640 px, thesis 5.2):
//   real: graf3.png, a photograph of the graffiti wall from a viewpoint ~40-50 degrees from
//         graf1.png's (the model), ground truth H1to3p.xml; at full size (640x512) and shrunk
//         to 0.6 and 0.45 of graf3 onto a cluttered 640x480 frame (real viewpoint, synthetic scale);
//   slant S: every database photo warped as a pinhole camera (f = 525 px) sees a poster turned by
//         S = 20, 40 or 60 degrees about its vertical axis and +-10 about its horizontal one,
//         pasted onto a cluttered frame (synthetic warps of real photos, exact ground truth).
//
// "ours, unguided" is our outline with guided matching switched off (the same features, a second
// recognizer): what the refinement gave before guided matching was added.
//
//   bench_sift_real_pairs [--detectors D,HA,HE,...] [--default-malloc]

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <limits>
#include <map>
#include <memory>
#include <numbers>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "bench/support/opencv_photos.h"
#include "core/heap_settings.h"
#include "core/statistics.h"
#include "perception/evaluation/detection_scoring.h"
#include "perception/evaluation/planar_scenes.h"
#include "perception/features/detect_features.h"
#include "perception/sift_recognition/sift_presets.h"
#include "perception/sift_recognition/sift_recognizer.h"

namespace {

using robotd::Median;
using namespace robotd::perception;

double ThreadCpuMs() {
  timespec now{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &now);
  return now.tv_sec * 1e3 + now.tv_nsec / 1e6;
}

const char* kObjects[] = {"graf1.png",  "box.png",    "starry_night.jpg", "building.jpg",
                          "fruits.jpg", "baboon.jpg", "aero1.jpg",        "butterfly.jpg",
                          "home.jpg",   "board.jpg",  "smarties.png",     "HappyFish.jpg"};
const char* kBackgrounds[] = {"pic1.png", "pic3.png", "pic5.png", "pic6.png", "blox.jpg", "left.jpg"};

cv::Mat ReadPhoto(const std::string& name) {
  return robotd::bench::ReadOpenCvPhoto("bench_sift_real_pairs", name);
}

cv::Mat Resized(const cv::Mat& image, double factor) {
  cv::Mat resized;
  cv::resize(image, resized, cv::Size(), factor, factor, factor < 1 ? cv::INTER_AREA : cv::INTER_LINEAR);
  return resized;
}

cv::Matx33d Scaling(double s) { return cv::Matx33d(s, 0, 0, 0, s, 0, 0, 0, 1); }

// A 640x480 crop of a background photo at its own resolution, dimmed to 70% contrast.
cv::Mat Clutter(int index) {
  cv::Mat source = ReadPhoto(kBackgrounds[index % std::size(kBackgrounds)]);
  if (source.cols < 640 || source.rows < 480)
    source = Resized(source, std::max(640.0 / source.cols, 480.0 / source.rows) + 1e-3);
  cv::Mat crop = source(cv::Rect((source.cols - 640) / 2, (source.rows - 480) / 2, 640, 480)).clone();
  crop.convertTo(crop, -1, 0.7, 40);
  return crop;
}

void AddNoise(cv::Mat& image, cv::RNG& rng) {
  cv::Mat noise(image.size(), CV_16SC3), noisy;
  rng.fill(noise, cv::RNG::NORMAL, 0, 2);
  image.convertTo(noisy, CV_16S);
  noisy += noise;
  noisy.convertTo(image, CV_8U);
}

struct Scene {
  std::string set;  // "real", "slant 20", ...
  cv::Mat frame;
  int object = 0;     // index into kObjects
  cv::Matx33d truth;  // model -> frame
  cv::Rect photo;     // where the photo (graf3, or the warped poster's frame) lies in the frame
  std::optional<cv::Matx33d> photometric = std::nullopt;  // PhotometricReference
  std::vector<double> truth_photometric_px = {};          // the truth's corners against it (empty without it)
};

// The corners of a whole model image, as the database outlines a view without a box.
std::vector<cv::Point2f> ImageOutline(cv::Size size) {
  const float x1 = static_cast<float>(size.width - 1), y1 = static_cast<float>(size.height - 1);
  return {{0, 0}, {x1, 0}, {x1, y1}, {0, y1}};
}

// A second reference for the real pair, independent of every feature: the homography that aligns
// the model photo with graf3 in the frame photometrically (OpenCV's ECC, the enhanced correlation
// coefficient, over every pixel of the model that lands inside graf3, started from H1to3p). Where
// it and H1to3p disagree at the corners, a median corner error against either one cannot resolve
// that much. `rho`: ECC's final correlation coefficient.
std::optional<cv::Matx33d> PhotometricReference(const cv::Mat& model, const Scene& scene, double* rho) {
  cv::Mat model_gray, frame_gray;
  cv::cvtColor(model, model_gray, cv::COLOR_BGR2GRAY);
  cv::cvtColor(scene.frame, frame_gray, cv::COLOR_BGR2GRAY);
  // ECC's mask lies in the input (frame) image; it is warped back onto the model each iteration,
  // so model pixels that land outside graf3 (on the clutter, or off the frame) do not count.
  const cv::Rect inner(scene.photo.x + 3, scene.photo.y + 3, scene.photo.width - 6, scene.photo.height - 6);
  cv::Mat mask(scene.frame.size(), CV_8U, cv::Scalar(0));
  mask(inner).setTo(255);
  cv::Mat warp;
  cv::Mat(scene.truth * (1 / scene.truth(2, 2))).convertTo(warp, CV_32F);
  try {
    *rho = cv::findTransformECC(model_gray, frame_gray, warp, cv::MOTION_HOMOGRAPHY,
                                cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 200, 1e-7),
                                mask, 5);
  } catch (const cv::Exception& e) {
    std::fprintf(stderr, "bench_sift_real_pairs: ECC did not converge: %s\n", e.what());
    return std::nullopt;
  }
  cv::Matx33d result;
  warp.convertTo(cv::Mat(3, 3, CV_64F, result.val), CV_64F);
  return result * (1 / result(2, 2));
}

std::vector<Scene> MakeScenes(const std::vector<cv::Mat>& models, double model_scale_graf) {
  std::vector<Scene> scenes;
  const std::optional<GraffitiPair> graffiti = LoadGraffitiPair(ROBOTD_OPENCV_DATA_DIR);
  if (!graffiti) {
    std::fprintf(stderr, "bench_sift_real_pairs: graf1/graf3/H1to3p.xml missing\n");
    std::exit(1);
  }
  // model pixels -> graf1 pixels -> graf3 pixels -> frame pixels.
  const cv::Matx33d model_to_graf3 = graffiti->graf1_to_graf3 * Scaling(1 / model_scale_graf);
  const cv::Mat graf3 = Resized(graffiti->graf3, 0.8);
  scenes.push_back({.set = "real",
                    .frame = graf3,
                    .truth = Scaling(0.8) * model_to_graf3,
                    .photo = cv::Rect(cv::Point(), graf3.size())});
  int background = 0;
  for (const double s : {0.6, 0.45}) {
    cv::Mat frame = Clutter(background++);
    const cv::Mat small = Resized(graffiti->graf3, s);
    const cv::Point offset((640 - small.cols) / 2 + (s < 0.5 ? 60 : -20), (480 - small.rows) / 2);
    small.copyTo(frame(cv::Rect(offset, small.size())));
    const cv::Matx33d shift(1, 0, offset.x, 0, 1, offset.y, 0, 0, 1);
    scenes.push_back({.set = "real",
                      .frame = frame,
                      .truth = shift * Scaling(s) * model_to_graf3,
                      .photo = cv::Rect(offset, small.size())});
  }
  cv::RNG rng(20261215);
  for (const double slant_deg : {20.0, 40.0, 60.0}) {
    for (size_t o = 0; o < models.size(); ++o) {
      SlantedView view;
      const double sign = (o % 2 == 0) ? 1 : -1;
      view.yaw_rad = sign * slant_deg * std::numbers::pi / 180;
      view.pitch_rad = rng.uniform(-10.0, 10.0) * std::numbers::pi / 180;
      view.roll_rad = rng.uniform(-8.0, 8.0) * std::numbers::pi / 180;
      view.width_px = rng.uniform(280.0, 360.0);
      view.center_px = cv::Point2d(320 + rng.uniform(-60.0, 60.0), 240 + rng.uniform(-40.0, 40.0));
      Scene scene;
      scene.set = "slant " + std::to_string(static_cast<int>(slant_deg));
      scene.object = static_cast<int>(o);
      scene.truth = SlantedPosterHomography(models[o].size(), view);
      scene.frame = Clutter(background++);
      scene.photo = cv::Rect(0, 0, scene.frame.cols, scene.frame.rows);
      PastePerspective(scene.frame, models[o], scene.truth);
      cv::GaussianBlur(scene.frame, scene.frame, cv::Size(0, 0), 0.6);
      scenes.push_back(std::move(scene));
    }
  }
  for (Scene& scene : scenes) AddNoise(scene.frame, rng);
  for (size_t s = 0; s < scenes.size(); ++s) {
    Scene& scene = scenes[s];
    double rho = 0;
    scene.photometric = PhotometricReference(models[scene.object], scene, &rho);
    if (!scene.photometric) continue;
    const std::vector<cv::Point2f> corners = ImageOutline(models[scene.object].size());
    scene.truth_photometric_px =
        CornerErrorsPx(ProjectCorners(scene.truth, corners), *scene.photometric, corners);
    if (rho < 0.6)
      std::fprintf(stderr, "bench_sift_real_pairs: frame %zu (%s): ECC correlation only %.3f\n", s,
                   scene.set.c_str(), rho);
    if (scene.set == "real") {
      std::fprintf(
          stderr,
          "real frame %zu: ECC correlation %.3f; H1to3p against the photometric reference, corners px", s,
          rho);
      for (double e : scene.truth_photometric_px) std::fprintf(stderr, " %.2f", e);
      std::fprintf(stderr, "\n");
    }
  }
  return scenes;
}

// OpenCV's robust homography estimators beside the baseline (RANSAC, 3 px): how far the real
// pair's corner errors move with the estimator and its threshold alone, on the same matches.
struct Estimator {
  const char* name;
  int method;
  double threshold_px;
};
constexpr Estimator kEstimators[] = {
    {"RANSAC 1.5 px", cv::RANSAC, 1.5}, {"RANSAC 2 px", cv::RANSAC, 2.0},
    {"RANSAC 2.5 px", cv::RANSAC, 2.5}, {"RANSAC 3 px (the baseline)", cv::RANSAC, 3.0},
    {"RANSAC 4 px", cv::RANSAC, 4.0},   {"RANSAC 5 px", cv::RANSAC, 5.0},
    {"LMEDS", cv::LMEDS, 3.0},          {"USAC_MAGSAC 3 px", cv::USAC_MAGSAC, 3.0}};

std::optional<cv::Matx33d> OpenCvHomography(const std::vector<cv::Point2f>& model_points,
                                            const std::vector<cv::Point2f>& frame_points, int method,
                                            double threshold_px) {
  const cv::Mat h = cv::findHomography(model_points, frame_points, method, threshold_px);
  if (h.empty()) return std::nullopt;
  cv::Matx33d result;
  h.convertTo(cv::Mat(3, 3, CV_64F, result.val), CV_64F);
  return result;
}

struct SetResult {
  int instances = 0, true_positives = 0, false_positives = 0, homography_used = 0;
  std::vector<double> ours_px, unguided_px, affine_px, opencv_px;
  // Real set only: OpenCV's robust estimators over the same ratio-test matches, by estimator.
  std::map<std::string, std::vector<double>> estimator_px;
  // Corner errors of the true positives against the photometric reference (PhotometricReference).
  std::vector<double> ours_photometric_px, opencv_photometric_px;
  double features_cpu_ms = 0, rest_cpu_ms = 0;
  int frames = 0;
};

std::string Fixed(double value, int digits) {
  if (std::isnan(value)) return "-";
  char text[32];
  std::snprintf(text, sizeof text, "%.*f", digits, value);
  return text;
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> combinations{"D",    "HA",   "HE",    "M",      "HEL",
                                        "D+HA", "D+HE", "HA+HE", "D+HE+M", "M+HA+HE"};
  bool default_malloc = false;
  double orientation_deg = -1, scale_factor = -1;  // < 0: the preset's pose-agreement check
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--default-malloc") == 0) {
      default_malloc = true;
    } else if (std::strcmp(argv[i], "--detectors") == 0 && i + 1 < argc) {
      combinations.clear();
      std::stringstream list(argv[++i]);
      for (std::string item; std::getline(list, item, ',');) combinations.push_back(item);
    } else if (std::strcmp(argv[i], "--agreement") == 0 && i + 2 < argc) {
      orientation_deg = std::atof(argv[++i]);
      scale_factor = std::atof(argv[++i]);
    } else {
      std::fprintf(stderr,
                   "usage: bench_sift_real_pairs [--detectors D,HA,...] [--agreement ORIENTATION_DEG SCALE_FACTOR] "
                   "[--default-malloc]\n");
      return 2;
    }
  }
  if (!default_malloc) robotd::KeepImageBuffersInHeap();
  cv::setNumThreads(1);
  std::vector<cv::Mat> models;
  for (const char* name : kObjects) {
    const cv::Mat photo = ReadPhoto(name);
    models.push_back(Resized(photo, 640.0 / std::max(photo.cols, photo.rows)));
  }
  const double graf_scale = 640.0 / 800.0;
  const std::vector<Scene> scenes = MakeScenes(models, graf_scale);
  const std::vector<std::string> sets{"real", "slant 20", "slant 40", "slant 60"};

  std::printf(
      "| detectors | set | found / instances | FP | recall | precision | homography used | corner px: ours "
      "| ours, unguided | affine | OpenCV findHomography | features ms | rest ms |\n");
  std::printf("|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n");
  std::vector<std::pair<std::string, SetResult>> spread;  // each combination's real set
  for (const std::string& detectors : combinations) {
    SiftRecognizerOptions options = SiftRecognitionPreset("default");
    options.detectors = detectors;
    if (orientation_deg >= 0) options.max_orientation_error_rad = orientation_deg * M_PI / 180;  // 0: off
    if (scale_factor >= 1) options.max_scale_error_factor = scale_factor;
    auto database = std::make_shared<SiftObjectDatabase>(detectors);
    for (size_t i = 0; i < models.size(); ++i)
      database->AddObject(kObjects[i], {ModelImage{models[i], {}, {}}});
    const SiftRecognizer recognizer(database, options);
    SiftRecognizerOptions unguided_options = options;
    unguided_options.guided.enabled = false;
    const SiftRecognizer unguided(database, unguided_options);
    std::map<std::string, SetResult> results;
    for (size_t s = 0; s < scenes.size(); ++s) {
      const Scene& scene = scenes[s];
      SetResult& result = results[scene.set];
      const double cpu_start = ThreadCpuMs();
      const FeatureSet features =
          DetectFeatures(scene.frame, database->detectors(), database->feature_options());
      const double cpu_features = ThreadCpuMs();
      SiftRecognitionStatistics stats;
      const std::vector<Detection> detections =
          recognizer.RecognizeFeatures(features, scene.frame.size(), s, &stats);
      result.features_cpu_ms += cpu_features - cpu_start;
      result.rest_cpu_ms += ThreadCpuMs() - cpu_features;
      ++result.frames;
      ++result.instances;
      // The view's outline (the model image's corners), as the recognizer projects it.
      const std::vector<cv::Point2f>& corners = database->objects()[scene.object].views[0].outline;
      const std::vector<cv::Point2d> truth_corners = ProjectCorners(scene.truth, corners);
      std::vector<cv::Point2f> truth_f(truth_corners.begin(), truth_corners.end());
      const cv::Rect2d truth_box =
          cv::Rect2d(cv::boundingRect(truth_f)) & cv::Rect2d(0, 0, scene.frame.cols, scene.frame.rows);
      // The same frame without guided matching: the true positive's corners only.
      for (const Detection& detection : unguided.RecognizeFeatures(features, scene.frame.size(), s)) {
        if (detection.object != kObjects[scene.object] || IntersectionOverUnion(truth_box, detection.box) < 0.5)
          continue;
        for (double e : CornerErrorsPx(detection.outline, scene.truth, corners)) result.unguided_px.push_back(e);
        break;
      }
      bool found = false;
      for (size_t d = 0; d < detections.size(); ++d) {
        const Detection& detection = detections[d];
        if (found || detection.object != kObjects[scene.object] ||
            IntersectionOverUnion(truth_box, detection.box) < 0.5) {
          ++result.false_positives;
          std::fprintf(stderr,
                       "%s %s frame %zu: false positive %s (%d inliers, %zu ratio-test matches, %zu guided, %s, "
                       "IoU %.2f with the truth%s, truth %s)\n",
                       detectors.c_str(), scene.set.c_str(), s, detection.object.c_str(), detection.inliers,
                       stats.detection_matches[d].size(), stats.detection_guided_matches[d],
                       std::string(HomographyVerdictName(stats.detection_verdicts[d])).c_str(),
                       IntersectionOverUnion(truth_box, detection.box), found ? ", after the true positive" : "",
                       kObjects[scene.object]);
          continue;
        }
        found = true;
        ++result.true_positives;
        result.homography_used += detection.pose_model == PoseModel::kHomography;
        if (detection.pose_model != PoseModel::kHomography)
          std::fprintf(stderr, "%s %s frame %zu: affine kept (%s)\n", detectors.c_str(), scene.set.c_str(), s,
                       std::string(HomographyVerdictName(stats.detection_verdicts[d])).c_str());
        for (double e : CornerErrorsPx(detection.outline, scene.truth, corners)) result.ours_px.push_back(e);
        const std::vector<double> ours_photometric =
            scene.photometric ? CornerErrorsPx(detection.outline, *scene.photometric, corners)
                              : std::vector<double>{};
        result.ours_photometric_px.insert(result.ours_photometric_px.end(), ours_photometric.begin(),
                                          ours_photometric.end());
        if (scene.set == "real") {
          // How well the ground truth and our homography explain the ratio-test matches: when ours
          // explains more of them than the truth does, the matches themselves pull away from it.
          std::fprintf(stderr, "%s real frame %zu: %d inliers (%zu ratio-test matches, %zu guided), corners px",
                       detectors.c_str(), s, detection.inliers, stats.detection_matches[d].size(),
                       stats.detection_guided_matches[d]);
          for (double e : CornerErrorsPx(detection.outline, scene.truth, corners)) std::fprintf(stderr, " %.2f", e);
          for (const auto& [label, h] :
               {std::pair<const char*, cv::Matx33d>{"truth", scene.truth}, {"ours", detection.homography}}) {
            double sum = 0;
            int within = 0;
            for (const PointCorrespondence& p : stats.detection_matches[d]) {
              const double r = HomographyResidualPx(h, p);
              if (r <= 3) sum += r * r, ++within;
            }
            std::fprintf(stderr, "; %s: %d matches within 3 px, RMS %.2f px", label, within,
                         std::sqrt(sum / std::max(within, 1)));
          }
          if (scene.photometric) {
            std::fprintf(stderr, "; against the photometric reference, corners px: ours");
            for (double e : ours_photometric) std::fprintf(stderr, " %.2f", e);
          }
          std::fprintf(stderr, "\n");
        }
        for (double e : CornerErrorsPx(ProjectCorners(AffineAsHomography(detection.affine), corners),
                                       scene.truth, corners))
          result.affine_px.push_back(e);
        std::vector<cv::Point2f> model_points, frame_points;
        for (const PointCorrespondence& p : stats.detection_matches[d]) {
          model_points.emplace_back(p.model);
          frame_points.emplace_back(p.frame);
        }
        if (model_points.size() >= 4) {
          if (const auto opencv = OpenCvHomography(model_points, frame_points, cv::RANSAC, 3.0)) {
            for (double e : CornerErrorsPx(ProjectCorners(*opencv, corners), scene.truth, corners))
              result.opencv_px.push_back(e);
            if (scene.photometric)
              for (double e : CornerErrorsPx(ProjectCorners(*opencv, corners), *scene.photometric, corners))
                result.opencv_photometric_px.push_back(e);
          }
          if (scene.set == "real")
            for (const Estimator& estimator : kEstimators)
              if (const auto h =
                      OpenCvHomography(model_points, frame_points, estimator.method, estimator.threshold_px))
                for (double e : CornerErrorsPx(ProjectCorners(*h, corners), scene.truth, corners))
                  result.estimator_px[estimator.name].push_back(e);
        }
      }
    }
    for (const std::string& set : sets) {
      const SetResult& r = results[set];
      const int reported = r.true_positives + r.false_positives;
      std::printf("| %s | %s | %d / %d | %d | %s | %s | %d | %s | %s | %s | %s | %s | %s |\n", detectors.c_str(),
                  set.c_str(), r.true_positives, r.instances, r.false_positives,
                  Fixed(static_cast<double>(r.true_positives) / std::max(r.instances, 1), 2).c_str(),
                  reported ? Fixed(static_cast<double>(r.true_positives) / reported, 2).c_str() : "-",
                  r.homography_used, Fixed(Median(r.ours_px), 2).c_str(), Fixed(Median(r.unguided_px), 2).c_str(),
                  Fixed(Median(r.affine_px), 2).c_str(), Fixed(Median(r.opencv_px), 2).c_str(),
                  Fixed(r.features_cpu_ms / std::max(r.frames, 1), 0).c_str(),
                  Fixed(r.rest_cpu_ms / std::max(r.frames, 1), 1).c_str());
    }
    std::fflush(stdout);
    spread.push_back({detectors, results["real"]});
  }
  // The real pair's corner errors by estimator on the same matches: the spread of OpenCV's own
  // estimators is what the ground truth (itself an estimate) lets a median over 12 corners show.
  std::printf(
      "\nReal pair (graf1 -> graf3, 3 frames, 12 corners), median corner px by estimator on the same "
      "ratio-test matches:\n\n");
  std::printf("| detectors | ours |");
  for (const Estimator& estimator : kEstimators) std::printf(" %s |", estimator.name);
  std::printf(" OpenCV min - max |\n|---|---:|");
  for (size_t i = 0; i < std::size(kEstimators); ++i) std::printf("---:|");
  std::printf("---:|\n");
  for (const auto& [detectors, real] : spread) {
    std::printf("| %s | %s |", detectors.c_str(), Fixed(Median(real.ours_px), 2).c_str());
    double low = std::numeric_limits<double>::infinity(), high = -low;
    for (const Estimator& estimator : kEstimators) {
      const auto found = real.estimator_px.find(estimator.name);
      const double median = found == real.estimator_px.end() ? NAN : Median(found->second);
      if (!std::isnan(median)) low = std::min(low, median), high = std::max(high, median);
      std::printf(" %s |", Fixed(median, 2).c_str());
    }
    std::printf(" %s - %s |\n", Fixed(low, 2).c_str(), Fixed(high, 2).c_str());
  }
  // The truth against the photometric reference, by set (per scene: whatever each combination found).
  const auto truth_photometric_of = [&](const std::string& set) {
    std::vector<double> errors;
    for (const Scene& scene : scenes)
      if (scene.set == set)
        errors.insert(errors.end(), scene.truth_photometric_px.begin(), scene.truth_photometric_px.end());
    return errors;
  };
  const std::vector<double> truth_photometric_px = truth_photometric_of("real");
  std::printf(
      "\nReal pair, median corner px against the photometric reference (ECC over every pixel of graf1 inside "
      "graf3, from H1to3p), beside H1to3p; H1to3p itself is %s px (%zu corners) from it:\n\n",
      Fixed(Median(truth_photometric_px), 2).c_str(), truth_photometric_px.size());
  std::printf(
      "| detectors | ours vs H1to3p | ours vs photometric | OpenCV RANSAC 3 px vs H1to3p "
      "| OpenCV RANSAC 3 px vs photometric |\n|---|---:|---:|---:|---:|\n");
  for (const auto& [detectors, real] : spread)
    std::printf("| %s | %s (%zu) | %s (%zu) | %s | %s |\n", detectors.c_str(),
                Fixed(Median(real.ours_px), 2).c_str(), real.ours_px.size(),
                Fixed(Median(real.ours_photometric_px), 2).c_str(), real.ours_photometric_px.size(),
                Fixed(Median(real.opencv_px), 2).c_str(),
                Fixed(Median(real.opencv_photometric_px), 2).c_str());
  // The same reference where the truth is exact: how close ECC comes to it on the synthetic slants
  // (the whole frame is the photo there, so the mask only keeps out what leaves the frame).
  std::printf("\nThe photometric reference against the exact truth of the synthetic slants, median corner px:");
  for (const std::string& set : sets) {
    if (set == "real") continue;
    const std::vector<double> errors = truth_photometric_of(set);
    std::printf(" %s %s (%zu corners);", set.c_str(), Fixed(Median(errors), 2).c_str(), errors.size());
  }
  std::printf("\n");
  return 0;
}
