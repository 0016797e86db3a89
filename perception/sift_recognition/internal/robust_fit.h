#pragma once
// What the affine IRLS (thesis ch. 5) and the homography IRLS (issue 18) share: the Tukey
// biweights of one reweighting round, and the inliers of the final pose.
#include <algorithm>
#include <cmath>
#include <optional>
#include <span>
#include <vector>

#include "perception/sift_recognition/affine_estimation.h"

namespace robotd::perception::internal {

// Tukey biweights of `residuals` (pixels): cutoff = tukey_constant x the robust scale
// (1.4826 x median, at least min_sigma_px; a non-finite median, from points mapped to infinity,
// leaves the floor), at most max_cutoff_px when given.
inline void TukeyWeights(std::span<const double> residuals, double tukey_constant, double min_sigma_px,
                         std::optional<double> max_cutoff_px, std::vector<double>& weights) {
  weights.resize(residuals.size());
  if (residuals.empty()) return;
  std::vector<double> sorted(residuals.begin(), residuals.end());
  std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
  const double median = sorted[sorted.size() / 2];
  const double sigma = std::max(min_sigma_px, std::isfinite(median) ? 1.4826 * median : 0.0);
  double cutoff = tukey_constant * sigma;
  if (max_cutoff_px) cutoff = std::min(cutoff, *max_cutoff_px);
  for (size_t i = 0; i < residuals.size(); ++i) {
    const double u = residuals[i] / cutoff;
    weights[i] = u < 1 ? (1 - u * u) * (1 - u * u) : 0.0;
  }
}

// Iteratively reweighted least squares (thesis ch. 5): weights the points by the Tukey biweight
// of their residual_px(model, point) under the current model and refits (refit(weights) ->
// optional model), until converged(next, current) or options.max_iterations rounds. `options`
// is an IrlsOptions or a HomographyIrlsOptions: the cutoff is tukey_constant x the robust scale
// (at least min_sigma_px), capped at max_cutoff_thresholds x inlier_threshold_px from the first
// round when `start` is a given pose, else from the second (far points cannot be inliers, and a
// median dominated by outliers must not widen the cutoff to them). Returns the last model;
// `start` when the first refit fails.
template <typename Options, typename Model, typename Residual, typename Refit, typename Converged>
Model IterateTukeyIrls(std::span<const PointCorrespondence> points, const Model& start, bool start_given,
                       const Options& options, Residual residual_px, Refit refit, Converged converged) {
  const double max_cutoff_px = options.max_cutoff_thresholds * options.inlier_threshold_px;
  Model current = start;
  std::vector<double> weights, residuals(points.size());
  for (int iteration = 0; iteration < options.max_iterations; ++iteration) {
    for (size_t i = 0; i < points.size(); ++i) residuals[i] = residual_px(current, points[i]);
    TukeyWeights(residuals, options.tukey_constant, options.min_sigma_px,
                 start_given || iteration > 0 ? std::optional(max_cutoff_px) : std::nullopt, weights);
    const std::optional<Model> next = refit(weights);
    if (!next) break;
    const bool done = converged(*next, current);
    current = *next;
    if (done) break;
  }
  return current;
}

// Indices of the correspondences whose residual_px(point) is at most threshold_px; their RMS
// residual in *rms (0 for none) when rms is given.
template <typename ResidualPx>
std::vector<int> InliersWithin(std::span<const PointCorrespondence> points, double threshold_px, double* rms,
                               ResidualPx residual_px) {
  std::vector<int> inliers;
  double sum = 0;
  for (size_t i = 0; i < points.size(); ++i) {
    const double r = residual_px(points[i]);
    if (r <= threshold_px) {
      inliers.push_back(static_cast<int>(i));
      sum += r * r;
    }
  }
  if (rms != nullptr) *rms = inliers.empty() ? 0 : std::sqrt(sum / inliers.size());
  return inliers;
}

}  // namespace robotd::perception::internal
