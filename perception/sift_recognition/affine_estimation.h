#pragma once
// Affine pose between model and frame points (thesis ch. 5): least squares, Iteratively
// Reweighted Least Squares (robust to the outliers that survive the Hough transform) and RANSAC
// over minimal 3-point samples (run before IRLS in the thesis' stricter configurations). Pure;
// RANSAC takes a seed.
#include <cstdint>
#include <opencv2/core.hpp>
#include <optional>
#include <span>
#include <vector>

namespace robotd::perception {

struct PointCorrespondence {
  cv::Point2d model;  // model view pixels
  cv::Point2d frame;  // frame pixels
};

struct AffineFit {
  cv::Matx23d affine = cv::Matx23d::eye();  // frame = affine * [model; 1]
  std::vector<int> inliers;  // indices of correspondences within the inlier threshold, ascending
  double rms_error_px = 0;   // over the inliers
  bool valid = false;        // false: too few points or a degenerate (collinear) configuration
};

// Weighted least squares; nullopt when fewer than 3 points carry weight or they are collinear.
// `weights` empty means all 1.
std::optional<cv::Matx23d> FitAffineLeastSquares(std::span<const PointCorrespondence> points,
                                                 std::span<const double> weights = {});

// Residual |affine * model - frame| in pixels.
double AffineResidualPx(const cv::Matx23d& affine, const PointCorrespondence& point);

struct IrlsOptions {
  int max_iterations = 10;         // reweighting rounds; converges in a few
  double tukey_constant = 4.685;   // Tukey biweight c (95% efficiency for Gaussian noise)
  double min_sigma_px = 1.0;       // floor of the robust residual scale (1.4826 MAD), pixels
  double inlier_threshold_px = 5;  // final inlier test (callers scale it with the object's size)
  // Tukey cutoff at most this many inlier thresholds (after the first round, or from the start
  // with an initial pose): far points cannot be inliers, and a median dominated by outliers
  // (over 50%, when RANSAC ran first) must not widen the cutoff to them.
  double max_cutoff_thresholds = 2.0;
  int min_inliers = 3;  // thesis ch. 5: hypotheses with less support are discarded

  void Check() const;  // throws std::invalid_argument naming the field
};

// IRLS with Tukey's biweight, started from `initial` (e.g. a RANSAC pose) or from unweighted
// least squares. valid is false when fewer than min_inliers remain or the fit degenerates.
AffineFit FitAffineIrls(std::span<const PointCorrespondence> points, const IrlsOptions& options = {},
                        const std::optional<cv::Matx23d>& initial = std::nullopt);

struct RansacOptions {
  int max_iterations = 100;        // upper bound on 3-point samples
  double confidence = 0.99;        // stop once an all-inlier sample was drawn with this probability
  double inlier_threshold_px = 5;  // callers scale it with the object's size
  int min_inliers = 3;
  uint64_t seed = 1;

  void Check() const;  // throws std::invalid_argument naming the field
};

// The pose of the 3-point sample with most inliers, refit by least squares on them.
AffineFit FitAffineRansac(std::span<const PointCorrespondence> points, const RansacOptions& options = {});

}  // namespace robotd::perception
