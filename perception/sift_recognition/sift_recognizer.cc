#include "perception/sift_recognition/sift_recognizer.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <stdexcept>
#include <string>

#include "core/clock.h"
#include "core/options_check.h"
#include "perception/features/detect_features.h"

namespace robotd::perception {
namespace {

std::vector<cv::Point2d> ProjectOutline(const cv::Matx23d& a, const std::vector<cv::Point2f>& outline) {
  std::vector<cv::Point2d> projected;
  for (const cv::Point2f& p : outline)
    projected.emplace_back(a(0, 0) * p.x + a(0, 1) * p.y + a(0, 2), a(1, 0) * p.x + a(1, 1) * p.y + a(1, 2));
  return projected;
}

// How many distinct frame points the correspondences `indices` of `points` have.
size_t DistinctFramePoints(const std::vector<PointCorrespondence>& points, const std::vector<int>& indices) {
  std::vector<std::pair<double, double>> frame;
  frame.reserve(indices.size());
  for (int i : indices) frame.emplace_back(points[static_cast<size_t>(i)].frame.x, points[static_cast<size_t>(i)].frame.y);
  std::sort(frame.begin(), frame.end());
  return static_cast<size_t>(std::unique(frame.begin(), frame.end()) - frame.begin());
}

// Bucket size of the frame features for guided matching: about the inlier threshold (3 px and up).
constexpr double kGridCellPx = 8;

// A fitted pose that passed its checks, before the repeated-object rule.
struct Hypothesis {
  uint32_t object = 0;
  uint32_t view = 0;
  cv::Matx23d affine;
  cv::Matx33d homography = cv::Matx33d::eye();
  PoseModel pose_model = PoseModel::kAffine;
  std::vector<cv::Point2d> outline;
  int inliers = 0;
  double rms_px = 0;
  HomographyVerdict verdict = HomographyVerdict::kDisabled;
  size_t guided_matches = 0;
};

}  // namespace

void FrameAdaptationOptions::Check() const {
  OptionsCheck("FrameAdaptationOptions")
      .Positive("reference_contrast", reference_contrast)
      .That(min_threshold_scale > 0 && min_threshold_scale <= 1, "min_threshold_scale",
            "must be in (0, 1], got " + FormatOptionNumber(min_threshold_scale));
}

void SiftRecognizerOptions::Check() const {
  const OptionsCheck check("SiftRecognizerOptions");
  const std::string detectors_problem = DetectorCombinationProblem(detectors);
  check.That(detectors_problem.empty(), "detectors", detectors_problem)
      .InRange("distance_ratio", distance_ratio, 0, 1)
      .AtLeast("neighbors", neighbors, 2)
      .AtLeast("min_matches", min_matches, 3)  // three matches fix an affine pose
      .InRange("distinct_location_fraction", distinct_location_fraction, 0, 10)
      .InRange("max_orientation_error_rad", max_orientation_error_rad, 0, std::numbers::pi)
      .InRange("max_scale_error_factor", max_scale_error_factor, 1, 100)
      .AtLeast("inlier_threshold_fraction", inlier_threshold_fraction, 0)
      .Positive("min_inlier_threshold_px", min_inlier_threshold_px);
  search.Check();
  // min_votes and min_inliers are replaced by min_matches; the rest must hold.
  HoughOptions hough_used = hough;
  hough_used.min_votes = min_matches;
  hough_used.Check();
  RansacOptions ransac_used = ransac;
  ransac_used.min_inliers = min_matches;
  ransac_used.Check();
  IrlsOptions irls_used = irls;
  irls_used.min_inliers = min_matches;
  irls_used.Check();
  heuristics.Check();
  homography.Check();
  guided.Check();
  frame_adaptation.Check();
}

float DefaultDistanceRatio(DetectorKind detector) {
  switch (detector) {
    case DetectorKind::kDoG:
      return 0.7f;
    case DetectorKind::kMser:
      return 0.7f;
    case DetectorKind::kHarrisAffine:
    case DetectorKind::kHessianAffine:
    case DetectorKind::kHarrisLaplace:
    case DetectorKind::kHessianLaplace:
      return 0.6f;
  }
  return 0.7f;
}

SiftRecognizer::SiftRecognizer(std::shared_ptr<const SiftObjectDatabase> database,
                               SiftRecognizerOptions options)
    : database_(std::move(database)), options_(std::move(options)) {
  options_.Check();
  if (!database_) throw std::invalid_argument("SiftRecognizer: no database");
  if (database_->objects().empty())
    throw std::invalid_argument("SiftRecognizer: the database has no objects");
  const std::string detectors = FormatDetectorCombination(ParseDetectorCombination(options_.detectors));
  if (detectors != database_->detectors())
    throw std::invalid_argument("SiftRecognizer: options.detectors \"" + detectors +
                                "\" differ from the database's \"" + database_->detectors() + "\"");
  options_.hough.min_votes = options_.min_matches;
  options_.irls.min_inliers = options_.min_matches;
  options_.ransac.min_inliers = options_.min_matches;

  database_revision_ = database_->revision();
  const auto& objects = database_->objects();
  std::vector<cv::Mat> blocks;
  for (uint32_t o = 0; o < objects.size(); ++o) {
    for (const ObjectView& view : objects[o].views) {
      const uint32_t view_index = static_cast<uint32_t>(views_.size());
      views_.push_back({o, &view});
      const cv::Rect2f bounds = cv::boundingRect(view.outline);
      HoughViewGeometry geometry;
      geometry.center = cv::Point2f(bounds.x + bounds.width / 2, bounds.y + bounds.height / 2);
      geometry.size_px = std::max({bounds.width, bounds.height, 1.0f});
      view_geometry_.push_back(geometry);
      for (uint32_t f = 0; f < view.features.size(); ++f) rows_.push_back({o, view_index, f});
      if (!view.features.empty()) blocks.push_back(view.features.descriptors);
    }
  }
  cv::vconcat(blocks, descriptors_);
  index_ = BuildNearestNeighborIndex(descriptors_, options_.search);
}

std::vector<Detection> SiftRecognizer::Recognize(const cv::Mat& frame, uint64_t frame_sequence,
                                                 SiftRecognitionStatistics* statistics,
                                                 FeatureSet* frame_features) const {
  const std::chrono::steady_clock::time_point start = std::chrono::steady_clock::now();
  FeatureOptions feature_options = database_->feature_options();
  double threshold_scale = 1;
  if (options_.frame_adaptation.enabled && !frame.empty()) {
    cv::Mat grey = frame;
    if (frame.channels() == 3) cv::cvtColor(frame, grey, cv::COLOR_BGR2GRAY);
    cv::Scalar mean, deviation;
    cv::meanStdDev(grey, mean, deviation);
    threshold_scale = std::clamp(deviation[0] / options_.frame_adaptation.reference_contrast,
                                 options_.frame_adaptation.min_threshold_scale, 1.0);
    feature_options.dog.contrast_threshold *= threshold_scale;
    feature_options.covariant.hessian_peak_threshold *= threshold_scale * threshold_scale;
  }
  FeatureSet features = DetectFeatures(frame, database_->detectors(), feature_options);
  const double features_ms = MillisecondsSince(start);
  std::vector<Detection> detections = RecognizeFeatures(features, frame.size(), frame_sequence, statistics);
  if (statistics != nullptr) {
    statistics->features_ms = features_ms;
    statistics->threshold_scale = threshold_scale;
  }
  if (frame_features != nullptr) *frame_features = std::move(features);
  return detections;
}

std::vector<Detection> SiftRecognizer::RecognizeFeatures(const FeatureSet& frame_features,
                                                         cv::Size frame_size, uint64_t frame_sequence,
                                                         SiftRecognitionStatistics* statistics) const {
  if (database_->revision() != database_revision_)
    throw std::logic_error("SiftRecognizer: the database changed after the recognizer was built");
  SiftRecognitionStatistics stats;
  stats.frame_features = frame_features.size();
  std::vector<Detection> detections;
  if (frame_features.empty()) {
    if (statistics != nullptr) *statistics = stats;
    return detections;
  }

  // Matching: k neighbours over all models; the second neighbour is the nearest of another object.
  std::chrono::steady_clock::time_point stage = std::chrono::steady_clock::now();
  const int k = std::min<int>(options_.neighbors, std::max(1, index_->size()));
  const Neighbors neighbors = index_->Search(frame_features.descriptors, k);
  std::vector<PoseVote> votes;
  std::vector<std::pair<cv::Matx22f, cv::Matx22f>> vote_frames;  // model, frame feature Frame() per vote
  for (int q = 0; q < neighbors.indices.rows; ++q) {
    const int* idx = neighbors.indices.ptr<int>(q);
    const float* dist = neighbors.distances.ptr<float>(q);
    if (idx[0] < 0) continue;
    const ModelFeatureRef& nearest = rows_[idx[0]];
    float second = std::numeric_limits<float>::infinity();
    for (int j = 1; j < k; ++j) {
      if (idx[j] < 0) break;
      second = dist[j];
      if (rows_[idx[j]].object != nearest.object) break;
    }
    const Feature& frame_feature = frame_features.features[q];
    const float threshold =
        options_.distance_ratio > 0 ? options_.distance_ratio : DefaultDistanceRatio(frame_feature.detector);
    if (std::isfinite(second) && !(dist[0] < threshold * second)) continue;
    const Feature& model_feature = views_[nearest.view].view->features.features[nearest.feature];
    PoseVote vote;
    vote.view = nearest.view;
    vote.model_position = model_feature.position;
    vote.model_scale = model_feature.scale;
    vote.model_orientation_rad = model_feature.orientation_rad;
    vote.frame_position = frame_feature.position;
    vote.frame_scale = frame_feature.scale;
    vote.frame_orientation_rad = frame_feature.orientation_rad;
    votes.push_back(vote);
    vote_frames.emplace_back(model_feature.Frame(), frame_feature.Frame());
  }
  stats.matches = votes.size();
  stats.matching_ms = MillisecondsSince(stage);

  stage = std::chrono::steady_clock::now();
  const std::vector<HoughCluster> clusters = ClusterPoseVotes(votes, view_geometry_, options_.hough);
  stats.clusters = clusters.size();
  stats.hough_ms = MillisecondsSince(stage);

  // Every match of each view, for the homography refinement (a slanted object's matches spread
  // over several Hough bins; NMS keeps one).
  std::vector<std::vector<PointCorrespondence>> view_matches(views_.size());
  for (const PoseVote& vote : votes)
    view_matches[vote.view].push_back({cv::Point2d(vote.model_position), cv::Point2d(vote.frame_position)});

  std::vector<Hypothesis> hypotheses;
  std::vector<PointCorrespondence> points;
  std::optional<FrameFeatureGrid> grid;  // built for the first hypothesis that needs guided matching
  for (size_t c = 0; c < clusters.size(); ++c) {
    const HoughCluster& cluster = clusters[c];
    points.clear();
    for (int v : cluster.votes)
      points.push_back({cv::Point2d(votes[v].model_position), cv::Point2d(votes[v].frame_position)});
    const double bin_scale = std::pow(options_.hough.scale_bin_factor, cluster.scale_bin + 0.5);
    const double threshold_px =
        std::max(options_.min_inlier_threshold_px,
                 options_.inlier_threshold_fraction * bin_scale * view_geometry_[cluster.view].size_px);
    std::optional<cv::Matx23d> initial;
    if (options_.use_ransac) {
      stage = std::chrono::steady_clock::now();
      RansacOptions ransac = options_.ransac;
      ransac.inlier_threshold_px = threshold_px;
      ransac.seed = options_.ransac.seed + c;
      const AffineFit fit = FitAffineRansac(points, ransac);
      stats.ransac_ms += MillisecondsSince(stage);
      if (!fit.valid) continue;
      initial = fit.affine;
    }
    stage = std::chrono::steady_clock::now();
    IrlsOptions irls = options_.irls;
    irls.inlier_threshold_px = threshold_px;
    const AffineFit fit = FitAffineIrls(points, irls, initial);
    stats.irls_ms += MillisecondsSince(stage);
    if (!fit.valid) continue;
    ++stats.poses_fitted;
    const size_t enough = static_cast<size_t>(options_.min_matches);
    if (DistinctFrameLocations(points, fit.inliers, options_.distinct_location_fraction * threshold_px, enough) <
        enough) {
      ++stats.rejected_clustered;
      continue;
    }
    if (options_.max_orientation_error_rad > 0) {
      // The agreeing inliers, again at min_matches distinct places (as above).
      std::vector<std::pair<cv::Matx22f, cv::Matx22f>> inlier_frames;
      for (int i : fit.inliers) inlier_frames.push_back(vote_frames[cluster.votes[i]]);
      std::vector<int> agreeing;
      for (int k : AgreeingFrames(fit.affine, inlier_frames, options_.max_orientation_error_rad,
                                  options_.max_scale_error_factor))
        agreeing.push_back(fit.inliers[static_cast<size_t>(k)]);
      if (DistinctFrameLocations(points, agreeing, options_.distinct_location_fraction * threshold_px, enough) <
          enough) {
        ++stats.rejected_disagreeing;
        continue;
      }
    }

    const ObjectView& view = *views_[cluster.view].view;
    if (options_.use_heuristics) {
      stage = std::chrono::steady_clock::now();
      const HeuristicVerdict verdict =
          CheckPosePlausibility(fit.affine, view.outline, frame_size, options_.heuristics);
      stats.heuristics_ms += MillisecondsSince(stage);
      if (verdict != HeuristicVerdict::kPlausible) {
        ++stats.rejected_by_heuristics;
        continue;
      }
    }
    Hypothesis hypothesis{
        views_[cluster.view].object,          cluster.view,       fit.affine,
        AffineAsHomography(fit.affine),       PoseModel::kAffine, ProjectOutline(fit.affine, view.outline),
        static_cast<int>(fit.inliers.size()), fit.rms_error_px};
    if (options_.homography.enabled) {
      stage = std::chrono::steady_clock::now();
      HomographyRefinement refined = RefineHomography(view_matches[cluster.view], fit.affine, view.outline,
                                                      threshold_px, options_.homography);
      // Eight parameters need min_inliers distinct places, not repeats of a few (as above): on
      // five to seven places a homography can follow a few clustered matches far off the object
      // (bench_sift_real_pairs, MSER at slant 40: IoU 0.44; the affine is kept instead).
      const auto enough_places = [&](std::span<const PointCorrespondence> matches, std::span<const int> inliers) {
        const size_t needed = static_cast<size_t>(options_.homography.min_inliers);
        return DistinctFrameLocations(matches, inliers, options_.distinct_location_fraction * threshold_px,
                                      needed) >= needed;
      };
      if (refined.verdict == HomographyVerdict::kUsed &&
          !enough_places(view_matches[cluster.view], refined.fit.inliers))
        refined.verdict = HomographyVerdict::kClustered;
      std::optional<size_t> refined_inliers;  // distinct frame features, when guided matches doubled some
      if (options_.guided.enabled) {
        // Guided matching from the best pose so far (the refined homography, else the affine),
        // then the refinement again on the ratio-test and the guided matches together. A
        // ratio-test match that guided matching finds again is in both sets, so it weighs twice
        // in the fit: it passed both tests (distinct against the whole database, and where the
        // pose puts it); ours, measured against the alternatives in docs/sift_recognition.md.
        // Its result replaces the first when it is used and has at least min_inliers distinct
        // frame features among its inliers; inliers are reported as distinct frame features.
        if (!grid) grid.emplace(frame_features, kGridCellPx);
        const cv::Matx33d pose = refined.verdict == HomographyVerdict::kUsed ? refined.fit.homography
                                                                            : AffineAsHomography(fit.affine);
        std::vector<PointCorrespondence> combined = view_matches[cluster.view];
        const std::vector<PointCorrespondence> guided =
            GuidedMatches(view.features, *grid, pose, threshold_px, options_.guided);
        hypothesis.guided_matches = guided.size();
        stats.guided_matches += guided.size();
        combined.insert(combined.end(), guided.begin(), guided.end());
        HomographyRefinement again =
            RefineHomography(combined, fit.affine, view.outline, threshold_px, options_.homography);
        if (again.verdict == HomographyVerdict::kUsed) {
          const size_t distinct = DistinctFramePoints(combined, again.fit.inliers);
          if (static_cast<int>(distinct) >= options_.homography.min_inliers && enough_places(combined, again.fit.inliers)) {
            refined = std::move(again);
            refined_inliers = distinct;
          }
        }
      }
      hypothesis.verdict = refined.verdict;
      if (refined.verdict == HomographyVerdict::kUsed) {
        hypothesis.homography = refined.fit.homography;
        hypothesis.pose_model = PoseModel::kHomography;
        hypothesis.outline.clear();
        for (const cv::Point2f& corner : view.outline)
          hypothesis.outline.push_back(*ProjectPoint(refined.fit.homography, cv::Point2d(corner)));
        hypothesis.inliers = static_cast<int>(refined_inliers ? *refined_inliers : refined.fit.inliers.size());
        hypothesis.rms_px = refined.fit.rms_error_px;
        ++stats.homographies;
      }
      stats.homography_ms += MillisecondsSince(stage);
    }
    hypotheses.push_back(std::move(hypothesis));
  }

  std::vector<int> kept(hypotheses.size());
  for (size_t i = 0; i < kept.size(); ++i) kept[i] = static_cast<int>(i);
  if (options_.use_heuristics) {
    stage = std::chrono::steady_clock::now();
    std::vector<PlacedHypothesis> placed;
    for (const Hypothesis& h : hypotheses)
      placed.push_back({static_cast<int>(h.object), h.outline, double(h.inliers)});
    kept = SuppressRepeatedObjects(placed, options_.heuristics);
    stats.rejected_by_heuristics += hypotheses.size() - kept.size();
    stats.heuristics_ms += MillisecondsSince(stage);
  }

  const cv::Rect2d frame_rect(0, 0, frame_size.width, frame_size.height);
  for (int i : kept) {
    const Hypothesis& h = hypotheses[i];
    Detection detection;
    detection.object = database_->objects()[h.object].name;
    detection.outline = h.outline;
    double min_x = h.outline[0].x, max_x = min_x, min_y = h.outline[0].y, max_y = min_y;
    for (const cv::Point2d& p : h.outline) {
      min_x = std::min(min_x, p.x), max_x = std::max(max_x, p.x);
      min_y = std::min(min_y, p.y), max_y = std::max(max_y, p.y);
    }
    // The box is the outline's bounding box clipped to the frame (what an annotator can mark).
    detection.box = cv::Rect2d(min_x, min_y, max_x - min_x, max_y - min_y) & frame_rect;
    detection.affine = h.affine;
    detection.has_affine = true;
    detection.homography = h.homography;
    detection.pose_model = h.pose_model;
    detection.inliers = h.inliers;
    detection.score = h.inliers;
    detection.method = RecognitionMethod::kSift;
    detection.frame_sequence = frame_sequence;
    detections.push_back(std::move(detection));
    if (statistics != nullptr) {
      stats.detection_matches.push_back(view_matches[h.view]);
      stats.detection_verdicts.push_back(h.verdict);
      stats.detection_guided_matches.push_back(h.guided_matches);
    }
  }
  stats.detections = detections.size();
  if (statistics != nullptr) *statistics = stats;
  return detections;
}

}  // namespace robotd::perception
