#pragma once
// Lowe's SIFT object recognition with the thesis' modifications (ch. 5, Fig. 5.1.a): frame
// features are matched to the whole object database at once (one nearest-neighbour index over
// every model), filtered by the distance-ratio test, clustered by a generalized Hough transform
// over the similarity pose, and each cluster's affine pose is estimated by IRLS (optionally after
// RANSAC) and checked by the heuristics of ch. 5. Recognize() is const and keeps no state.
#include <cstdint>
#include <memory>
#include <numbers>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "perception/detection.h"
#include "perception/features/feature.h"
#include "perception/matching/nearest_neighbors.h"
#include "perception/sift_recognition/affine_estimation.h"
#include "perception/sift_recognition/guided_matching.h"
#include "perception/sift_recognition/homography_estimation.h"
#include "perception/sift_recognition/hough_clustering.h"
#include "perception/sift_recognition/hypothesis_heuristics.h"
#include "perception/sift_recognition/object_database.h"

namespace robotd::perception {

// Thesis 5.2 ("Distance Ratio", Fig. 5.7.a): best f-measure at 0.6 for Harris/Hessian detectors,
// 0.7 for DoG (0.8 for SURF, which we do not have). MSER is not in that figure: 0.7 (ours).
float DefaultDistanceRatio(DetectorKind detector);

// Per-frame detector thresholds from the frame's contrast (issue 18). A dark or over-exposed frame
// (thesis Table 5.5 "illumination") scales every DoG value |D| with its grey-level spread, so the
// database's fixed contrast threshold drops most of its features; the threshold is scaled the
// same way for that frame (DoG linearly, the Hessian-based detectors' det(H) quadratically).
struct FrameAdaptationOptions {
  // On by default: tuned on the generated sequence of seed 1 (recall 0.73 -> 0.80, precision 1.00;
  // docs/sift_recognition.md "Blur and illumination").
  bool enabled = true;
  // Grey-level standard deviation (0..255) at or above which the database's thresholds apply;
  // ours: typical of the 640 px model photos and of normally exposed corridor frames (45-65).
  double reference_contrast = 45;
  double min_threshold_scale = 0.35;  // never below this share of the database threshold (ours)
  void Check() const;
};

struct SiftRecognizerOptions {
  // Detector combination of the frames; must equal the database's (checked at construction).
  std::string detectors = "D";
  // Nearest / second-nearest distance ratio below which a match is kept; 0 = per-detector
  // default (DefaultDistanceRatio). Lowe 2004 used 0.8; all Table 5.2 configurations use 0.8.
  float distance_ratio = 0;
  // The second neighbour is the nearest one of a different object (Lowe 2004 sec. 7.1), found
  // among this many neighbours; with none there, the farthest of them is used.
  int neighbors = 3;
  // Approximate search (FLANN kd-forest, thesis "Matching Method": much faster, small loss).
  NeighborSearchOptions search{.kind = NeighborSearchKind::kKdForest};
  // Minimum matches per Hough bin and inliers per pose (thesis: 3 by default; Table 5.2: 3-10).
  int min_matches = 3;
  // The pose's inliers must also lie at min_matches distinct places of the frame: inliers closer
  // together than this fraction of the inlier threshold count once. Several features at one spot
  // (DoG's extra orientations, nested MSERs, the regions of several detectors on one blob) are one
  // piece of evidence, and any three matches fit an affine pose exactly (ours, issue 18: the
  // near-duplicate and background false positives of bench_sift_real_pairs). 0 counts every match.
  double distinct_location_fraction = 1.0;
  // Lowe 2004 sec. 7 checks each match against the least-squares pose "within half the error
  // range used for the Hough bins": the pose's inliers must agree with it in orientation and scale
  // too, not in position only. With R = F_frame^-1 A F_model (the features' frames, the identity
  // for a perfect match), the nearest rotation to R may turn by at most
  // `max_orientation_error_rad`, and sqrt(det R) may be at most a factor `max_scale_error_factor`
  // from 1. Agreeing inliers at fewer than min_matches distinct places: no detection
  // (stats.rejected_disagreeing). Three matches fit an affine exactly,
  // wherever they are; three wrong ones rarely also agree with it in orientation and scale (ours,
  // issue 18: the DoG background false positive of bench_sift_real_pairs). Wider than Lowe's half
  // bins (15 degrees, sqrt(2)) because a slanted poster bends DoG's orientations and scales
  // against the affine; 20 degrees and 1.5 removed the same false positive and no true one
  // (docs/sift_recognition.md; AgreeingFrames). 0 turns the check off.
  double max_orientation_error_rad = 30.0 * std::numbers::pi / 180;
  double max_scale_error_factor = 2.0;
  HoughOptions hough;       // min_votes is replaced by min_matches
  bool use_ransac = false;  // RANSAC before IRLS (thesis Fig. 5.9, Table 5.2)
  RansacOptions ransac;     // threshold and min_inliers are replaced (below, min_matches)
  IrlsOptions irls;         // threshold and min_inliers are replaced (below, min_matches)
  // Inlier threshold = max(min_inlier_threshold_px, fraction x projected model size).
  double inlier_threshold_fraction = 0.02;
  double min_inlier_threshold_px = 3;
  bool use_heuristics = true;  // thesis ch. 5 heuristics (Table 5.2 "Heuristics")
  HeuristicOptions heuristics;
  // After the affine pose passed the heuristics (which assume it), a homography refined on the
  // view's matches gives the outline when it is well supported and conditioned (issue 18).
  HomographyRefinementOptions homography;
  // Then guided matches of the whole view under the best pose so far (the homography, else the
  // affine), and the refinement again on the ratio-test and guided matches together: its result
  // replaces the first when it is used and (if the first was used) explains as many of both sets
  // (issue 18; with the homography refinement only).
  GuidedMatchingOptions guided;
  FrameAdaptationOptions frame_adaptation;

  void Check() const;  // throws std::invalid_argument naming the field
};

// What one Recognize call did and how long each stage took (wall time, milliseconds).
struct SiftRecognitionStatistics {
  double features_ms = 0, matching_ms = 0, hough_ms = 0, ransac_ms = 0, irls_ms = 0, heuristics_ms = 0;
  double homography_ms = 0;
  size_t frame_features = 0;
  double threshold_scale = 1;  // per-frame detector threshold scale (FrameAdaptationOptions)
  size_t matches = 0;          // after the ratio test
  size_t clusters = 0;         // Hough bins accepted
  size_t poses_fitted = 0;     // clusters that gave a valid pose
  size_t rejected_by_heuristics = 0;
  size_t rejected_clustered = 0;  // poses whose inliers lie at fewer than min_matches distinct places
  size_t rejected_disagreeing = 0;  // poses with fewer than min_matches inliers agreeing in orientation and scale
  size_t homographies = 0;  // hypotheses whose outline comes from the refined homography
  size_t guided_matches = 0;  // found by guided matching, over all hypotheses of the frame
  size_t detections = 0;
  // Per detection (same order): every ratio-test match of the detected model view, model -> frame
  // pixels, i.e. the matches the homography was refined on before guided matching added its own
  // (for baselines and diagnostics).
  std::vector<std::vector<PointCorrespondence>> detection_matches;
  std::vector<HomographyVerdict> detection_verdicts;  // per detection: why its outline model was chosen
  std::vector<size_t> detection_guided_matches;       // per detection: guided matches of its hypothesis
  double TotalMs() const {
    return features_ms + matching_ms + hough_ms + ransac_ms + irls_ms + heuristics_ms + homography_ms;
  }
};

class SiftRecognizer {
 public:
  // Builds the one index over all models. Throws std::invalid_argument for a null or empty
  // database, mismatched detectors or a bad option (named).
  SiftRecognizer(std::shared_ptr<const SiftObjectDatabase> database, SiftRecognizerOptions options = {});

  // Extracts the frame's features (database detectors and feature options, the thresholds scaled
  // by the frame adaptation: statistics->threshold_scale), then recognizes. `frame_features`, when
  // given, receives those features (so another recognizer can reuse them).
  std::vector<Detection> Recognize(const cv::Mat& frame, uint64_t frame_sequence = 0,
                                   SiftRecognitionStatistics* statistics = nullptr,
                                   FeatureSet* frame_features = nullptr) const;
  // The same on features extracted by the caller.
  std::vector<Detection> RecognizeFeatures(const FeatureSet& frame_features, cv::Size frame_size,
                                           uint64_t frame_sequence = 0,
                                           SiftRecognitionStatistics* statistics = nullptr) const;

  const SiftRecognizerOptions& options() const { return options_; }
  const SiftObjectDatabase& database() const { return *database_; }

 private:
  struct ModelFeatureRef {
    uint32_t object = 0;
    uint32_t view = 0;  // index into views_
    uint32_t feature = 0;
  };
  struct IndexedView {
    uint32_t object = 0;
    const ObjectView* view = nullptr;
  };
  std::shared_ptr<const SiftObjectDatabase> database_;
  SiftRecognizerOptions options_;
  uint64_t database_revision_ = 0;
  std::vector<IndexedView> views_;
  std::vector<HoughViewGeometry> view_geometry_;
  std::vector<ModelFeatureRef> rows_;
  cv::Mat descriptors_;
  std::unique_ptr<NearestNeighborIndex> index_;
};

}  // namespace robotd::perception
