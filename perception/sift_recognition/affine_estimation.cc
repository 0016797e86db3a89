#include "perception/sift_recognition/affine_estimation.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <random>
#include <string>

#include "core/options_check.h"
#include "perception/sift_recognition/internal/robust_fit.h"

namespace robotd::perception {
namespace {

std::vector<int> InliersOf(const cv::Matx23d& affine, std::span<const PointCorrespondence> points,
                           double threshold_px, double* rms) {
  return internal::InliersWithin(points, threshold_px, rms,
                                 [&](const PointCorrespondence& p) { return AffineResidualPx(affine, p); });
}

}  // namespace

double AffineResidualPx(const cv::Matx23d& a, const PointCorrespondence& p) {
  const double x = a(0, 0) * p.model.x + a(0, 1) * p.model.y + a(0, 2) - p.frame.x;
  const double y = a(1, 0) * p.model.x + a(1, 1) * p.model.y + a(1, 2) - p.frame.y;
  return std::hypot(x, y);
}

std::optional<cv::Matx23d> FitAffineLeastSquares(std::span<const PointCorrespondence> points,
                                                 std::span<const double> weights) {
  if (!weights.empty() && weights.size() != points.size()) return std::nullopt;
  // Normal equations of the two independent rows, centred for conditioning.
  double total = 0;
  Eigen::Vector2d model_mean = Eigen::Vector2d::Zero(), frame_mean = Eigen::Vector2d::Zero();
  int weighted = 0;
  for (size_t i = 0; i < points.size(); ++i) {
    const double w = weights.empty() ? 1.0 : weights[i];
    if (w <= 0) continue;
    ++weighted;
    total += w;
    model_mean += w * Eigen::Vector2d(points[i].model.x, points[i].model.y);
    frame_mean += w * Eigen::Vector2d(points[i].frame.x, points[i].frame.y);
  }
  if (weighted < 3 || total <= 0) return std::nullopt;
  model_mean /= total;
  frame_mean /= total;
  Eigen::Matrix2d mm = Eigen::Matrix2d::Zero(), fm = Eigen::Matrix2d::Zero();
  for (size_t i = 0; i < points.size(); ++i) {
    const double w = weights.empty() ? 1.0 : weights[i];
    if (w <= 0) continue;
    const Eigen::Vector2d m = Eigen::Vector2d(points[i].model.x, points[i].model.y) - model_mean;
    const Eigen::Vector2d f = Eigen::Vector2d(points[i].frame.x, points[i].frame.y) - frame_mean;
    mm += w * m * m.transpose();
    fm += w * f * m.transpose();
  }
  // Collinear (or coincident) model points: the 2x2 scatter is rank deficient.
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eigen(mm);
  const double largest = eigen.eigenvalues()(1), smallest = eigen.eigenvalues()(0);
  if (!(largest > 0) || smallest < 1e-6 * largest) return std::nullopt;
  const Eigen::Matrix2d a = fm * mm.inverse();
  const Eigen::Vector2d t = frame_mean - a * model_mean;
  if (!a.allFinite() || !t.allFinite()) return std::nullopt;
  return cv::Matx23d(a(0, 0), a(0, 1), t(0), a(1, 0), a(1, 1), t(1));
}

void IrlsOptions::Check() const {
  OptionsCheck("IrlsOptions")
      .AtLeast("max_iterations", max_iterations, 0)
      .Positive("tukey_constant", tukey_constant)
      .Positive("min_sigma_px", min_sigma_px)
      .Positive("inlier_threshold_px", inlier_threshold_px)
      .Positive("max_cutoff_thresholds", max_cutoff_thresholds)
      .AtLeast("min_inliers", min_inliers, 3);
}

void RansacOptions::Check() const {
  OptionsCheck("RansacOptions")
      .AtLeast("max_iterations", max_iterations, 1)
      .That(confidence > 0 && confidence < 1, "confidence",
            "must be in (0, 1), got " + FormatOptionNumber(confidence))
      .Positive("inlier_threshold_px", inlier_threshold_px)
      .AtLeast("min_inliers", min_inliers, 3);
}

AffineFit FitAffineIrls(std::span<const PointCorrespondence> points, const IrlsOptions& options,
                        const std::optional<cv::Matx23d>& initial) {
  options.Check();
  AffineFit fit;
  const std::optional<cv::Matx23d> start = initial ? initial : FitAffineLeastSquares(points);
  if (!start) return fit;
  fit.affine = internal::IterateTukeyIrls(
      points, *start, initial.has_value(), options, AffineResidualPx,
      [&](const std::vector<double>& weights) { return FitAffineLeastSquares(points, weights); },
      [](const cv::Matx23d& next, const cv::Matx23d& current) {
        return cv::norm(cv::Mat(next - current), cv::NORM_INF) < 1e-4;
      });
  fit.inliers = InliersOf(fit.affine, points, options.inlier_threshold_px, &fit.rms_error_px);
  fit.valid = static_cast<int>(fit.inliers.size()) >= std::max(3, options.min_inliers);
  return fit;
}

AffineFit FitAffineRansac(std::span<const PointCorrespondence> points, const RansacOptions& options) {
  options.Check();
  AffineFit best;
  const int n = static_cast<int>(points.size());
  if (n < 3) return best;
  std::mt19937_64 random(options.seed);
  std::uniform_int_distribution<int> pick(0, n - 1);
  int iterations_needed = options.max_iterations;
  size_t best_count = 0;
  for (int iteration = 0; iteration < iterations_needed && iteration < options.max_iterations; ++iteration) {
    int a = pick(random), b = pick(random), c = pick(random);
    if (a == b || b == c || a == c) continue;
    const PointCorrespondence sample[3] = {points[a], points[b], points[c]};
    const std::optional<cv::Matx23d> model = FitAffineLeastSquares(sample);
    if (!model) continue;
    size_t count = 0;
    for (const PointCorrespondence& p : points)
      count += AffineResidualPx(*model, p) <= options.inlier_threshold_px;
    if (count > best_count) {
      best_count = count;
      best.affine = *model;
      const double inlier_share = static_cast<double>(count) / n;
      const double all_inlier_sample = std::pow(inlier_share, 3);
      if (all_inlier_sample >= 1 - 1e-12) break;
      iterations_needed =
          static_cast<int>(std::ceil(std::log(1 - options.confidence) / std::log(1 - all_inlier_sample)));
    }
  }
  if (best_count < 3) return best;
  std::vector<PointCorrespondence> support;
  for (int i : InliersOf(best.affine, points, options.inlier_threshold_px, nullptr))
    support.push_back(points[i]);
  if (const auto refit = FitAffineLeastSquares(support)) best.affine = *refit;
  best.inliers = InliersOf(best.affine, points, options.inlier_threshold_px, &best.rms_error_px);
  best.valid = static_cast<int>(best.inliers.size()) >= std::max(3, options.min_inliers);
  return best;
}

}  // namespace robotd::perception
