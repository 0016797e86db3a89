#include "navigation/shot_registration.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <random>
#include <sstream>
#include <stdexcept>

#include "core/enum_names.h"
#include "perception/matching/descriptor_matching.h"

namespace robotd::navigation {

namespace shot_registration_cc {

void RequireRegistrationOption(bool ok, const char* field, const char* range, double value) {
  if (ok) return;
  std::ostringstream message;
  message << "ShotRegistrationOptions." << field << ": must be " << range << ", got " << value;
  throw std::invalid_argument(message.str());
}

// Rows of `set` whose feature lies in columns [x_min, x_max).
perception::FeatureSet InColumns(const perception::FeatureSet& set, double x_min, double x_max) {
  perception::FeatureSet subset;
  std::vector<int> rows;
  for (size_t i = 0; i < set.features.size(); ++i) {
    const double x = set.features[i].position.x;
    if (x >= x_min && x < x_max) rows.push_back(static_cast<int>(i));
  }
  subset.descriptors = cv::Mat(static_cast<int>(rows.size()), set.descriptors.cols, CV_32F);
  for (size_t k = 0; k < rows.size(); ++k) {
    subset.features.push_back(set.features[rows[k]]);
    set.descriptors.row(rows[k]).copyTo(subset.descriptors.row(static_cast<int>(k)));
  }
  return subset;
}

// Grey, Canny, edges on the mask's border removed (`edges`, CV_8U); returns them Gaussian-smoothed
// as CV_32F.
cv::Mat SmoothedEdges(const ProjectedShot& shot, const ShotRegistrationOptions& options, cv::Mat& edges) {
  cv::Mat grey;
  if (shot.image.channels() == 3) {
    cv::cvtColor(shot.image, grey, cv::COLOR_BGR2GRAY);
  } else {
    grey = shot.image;
  }
  cv::Canny(grey, edges, options.canny_low, options.canny_high);
  cv::Mat inner;
  cv::erode(shot.mask, inner, cv::Mat(), cv::Point(-1, -1), 3, cv::BORDER_CONSTANT, cv::Scalar(0));
  edges.setTo(0, inner == 0);
  cv::Mat smoothed;
  edges.convertTo(smoothed, CV_32F, 1.0 / 255);
  cv::GaussianBlur(smoothed, smoothed, cv::Size(0, 0), options.edge_blur_sigma_px);
  return smoothed;
}

// Offset of the maximum of a parabola through three samples, in (-0.5, 0.5).
double ParabolaPeak(float left, float centre, float right) {
  const double denominator = left - 2.0 * centre + right;
  if (denominator >= 0) return 0;
  return std::clamp(0.5 * (left - right) / denominator, -0.5, 0.5);
}

}  // namespace shot_registration_cc

using namespace shot_registration_cc;

std::string_view RegistrationMethodName(RegistrationMethod method) {
  static constexpr EnumName<RegistrationMethod> kNames[] = {{RegistrationMethod::kFeatures, "features"},
                                                            {RegistrationMethod::kEdges, "edges"},
                                                            {RegistrationMethod::kPanTilt, "ptu"}};
  return NameIn(kNames, method, "?");
}

void ShotRegistrationOptions::Check() const {
  RequireRegistrationOption(max_distance_ratio > 0 && max_distance_ratio <= 1, "max_distance_ratio",
                            "in (0, 1]", max_distance_ratio);
  RequireRegistrationOption(inlier_tolerance_px > 0, "inlier_tolerance_px", "positive", inlier_tolerance_px);
  RequireRegistrationOption(min_feature_inliers >= 2, "min_feature_inliers", ">= 2", min_feature_inliers);
  RequireRegistrationOption(ransac_iterations >= 1, "ransac_iterations", ">= 1", ransac_iterations);
  RequireRegistrationOption(max_pan_disagreement_rad > 0 && max_pan_disagreement_rad < M_PI / 4,
                            "max_pan_disagreement_rad", "in (0, pi/4)", max_pan_disagreement_rad);
  RequireRegistrationOption(max_vertical_px >= 0, "max_vertical_px", ">= 0", max_vertical_px);
  RequireRegistrationOption(canny_low >= 0 && canny_low <= canny_high, "canny_low", "in [0, canny_high]",
                            canny_low);
  RequireRegistrationOption(edge_blur_sigma_px > 0, "edge_blur_sigma_px", "positive", edge_blur_sigma_px);
  RequireRegistrationOption(min_edge_fraction >= 0 && min_edge_fraction < 1, "min_edge_fraction", "in [0, 1)",
                            min_edge_fraction);
  RequireRegistrationOption(min_edge_correlation > 0 && min_edge_correlation <= 1, "min_edge_correlation",
                            "in (0, 1]", min_edge_correlation);
  RequireRegistrationOption(min_peak_contrast >= 0 && min_peak_contrast < 1, "min_peak_contrast", "in [0, 1)",
                            min_peak_contrast);
  RequireRegistrationOption(min_overlap_px >= 4, "min_overlap_px", ">= 4", min_overlap_px);
}

bool RegisterByFeatures(const ProjectedShot& a, const perception::FeatureSet& features_a,
                        const ProjectedShot& b, const perception::FeatureSet& features_b,
                        double expected_tx_px, const ShotRegistrationOptions& options,
                        ShotRegistration* out) {
  out->feature_matches = 0;
  out->feature_inliers = 0;
  const double search_px = options.max_pan_disagreement_rad * a.focal_length_px;
  // Only the shared part can match: point_b.x = point_a.x + tx.
  const perception::FeatureSet shared_a =
      InColumns(features_a, -expected_tx_px - search_px, b.image.cols - expected_tx_px + search_px);
  const perception::FeatureSet shared_b =
      InColumns(features_b, expected_tx_px - search_px, a.image.cols + expected_tx_px + search_px);
  if (shared_a.empty() || shared_b.empty()) return false;
  perception::MatchOptions match;
  match.max_distance_ratio = options.max_distance_ratio;
  match.mutual = true;
  const std::vector<perception::FeatureMatch> matches =
      perception::MatchDescriptors(shared_b.descriptors, shared_a.descriptors, match);
  std::vector<cv::Point2d> displacements;
  for (const perception::FeatureMatch& m : matches) {
    const cv::Point2f pa = shared_a.features[m.train].position;
    const cv::Point2f pb = shared_b.features[m.query].position;
    const cv::Point2d d(pb.x - pa.x, pb.y - pa.y);
    if (std::abs(d.x - expected_tx_px) <= search_px && std::abs(d.y) <= options.max_vertical_px) {
      displacements.push_back(d);
    }
  }
  out->feature_matches = static_cast<int>(displacements.size());
  if (static_cast<int>(displacements.size()) < options.min_feature_inliers) return false;
  const double tolerance2 = options.inlier_tolerance_px * options.inlier_tolerance_px;
  auto count_inliers = [&](cv::Point2d hypothesis, cv::Point2d* mean) {
    int count = 0;
    cv::Point2d sum(0, 0);
    for (const cv::Point2d& d : displacements) {
      const cv::Point2d e = d - hypothesis;
      if (e.dot(e) <= tolerance2) {
        ++count;
        sum += d;
      }
    }
    if (count > 0) *mean = sum / count;
    return count;
  };
  // RANSAC on a one-match model (ch. 3.1 (i)); every match is a hypothesis when there are few.
  std::mt19937_64 rng(options.seed);
  std::uniform_int_distribution<size_t> pick(0, displacements.size() - 1);
  const bool exhaustive = static_cast<int>(displacements.size()) <= options.ransac_iterations;
  const size_t hypotheses =
      exhaustive ? displacements.size() : static_cast<size_t>(options.ransac_iterations);
  int best = 0;
  cv::Point2d best_mean;
  for (size_t h = 0; h < hypotheses; ++h) {
    cv::Point2d mean;
    const int count = count_inliers(displacements[exhaustive ? h : pick(rng)], &mean);
    if (count > best) best = count, best_mean = mean;
  }
  // Refit on the inliers of the mean until the set stops growing.
  for (int iteration = 0; iteration < 3 && best > 0; ++iteration) {
    cv::Point2d mean;
    const int count = count_inliers(best_mean, &mean);
    if (count < best) break;
    best = count;
    best_mean = mean;
  }
  out->feature_inliers = best;
  if (best < options.min_feature_inliers) return false;
  out->tx_px = best_mean.x;
  out->ty_px = best_mean.y;
  out->method = RegistrationMethod::kFeatures;
  return true;
}

bool RegisterByEdges(const ProjectedShot& a, const ProjectedShot& b, double expected_tx_px,
                     const ShotRegistrationOptions& options, ShotRegistration* out) {
  out->edge_correlation = 0;
  const int margin_x = static_cast<int>(std::ceil(options.max_pan_disagreement_rad * a.focal_length_px));
  const int margin_y = options.max_vertical_px;
  const int shift = static_cast<int>(std::lround(expected_tx_px));
  // The template: b's part that overlaps a at the expected shift (x_b = x_a + shift), less the
  // search margins.
  const int x0 = std::max(0, shift) + margin_x;
  const int x1 = std::min(b.image.cols, a.image.cols + shift) - margin_x;
  const int y0 = margin_y, y1 = b.image.rows - margin_y;
  if (x1 - x0 < options.min_overlap_px || y1 - y0 < options.min_overlap_px) return false;
  // Where it can lie in a.
  const int sx0 = x0 - shift - margin_x, sx1 = x1 - shift + margin_x;
  if (sx0 < 0 || sx1 > a.image.cols || b.image.rows > a.image.rows) return false;
  cv::Mat edges_a, edges_b;
  const cv::Mat smooth_a = SmoothedEdges(a, options, edges_a);
  const cv::Mat smooth_b = SmoothedEdges(b, options, edges_b);
  const cv::Rect template_rect(x0, y0, x1 - x0, y1 - y0);
  const cv::Rect search_rect(sx0, 0, sx1 - sx0, a.image.rows);
  const double area = template_rect.area();
  if (cv::countNonZero(edges_b(template_rect)) < options.min_edge_fraction * area ||
      cv::countNonZero(edges_a(search_rect)) < options.min_edge_fraction * area) {
    return false;
  }
  const cv::Mat template_edges = smooth_b(template_rect);
  cv::Mat correlation;
  cv::matchTemplate(smooth_a(search_rect), template_edges, correlation, cv::TM_CCORR_NORMED);
  double peak = 0;
  cv::Point at;
  cv::minMaxLoc(correlation, nullptr, &peak, nullptr, &at);
  out->edge_correlation = peak;
  if (!(peak >= options.min_edge_correlation)) return false;
  // Edges that run along the search direction (vertical edges for ty) leave the peak on a ridge:
  // that direction is then not measured. Vertically it is taken as 0 (the displacement the thesis
  // only allows, not needs); horizontally the registration is refused.
  const int zero_row = margin_y;
  if (correlation.rows > 1 &&
      peak - std::max(correlation.at<float>(0, at.x), correlation.at<float>(correlation.rows - 1, at.x)) <
          options.min_peak_contrast) {
    double row_peak = 0;
    cv::minMaxLoc(correlation.row(zero_row), nullptr, &row_peak, nullptr, &at);
    at.y = zero_row;
    peak = row_peak;
  } else if (at.y == 0 || at.y == correlation.rows - 1) {
    return false;  // a peak on the border of the search may be the slope of one outside it
  }
  if (at.x == 0 || at.x == correlation.cols - 1) return false;
  if (peak - std::max(correlation.at<float>(at.y, 0), correlation.at<float>(at.y, correlation.cols - 1)) <
      options.min_peak_contrast) {
    return false;
  }
  double dx = ParabolaPeak(correlation.at<float>(at.y, at.x - 1), correlation.at<float>(at.y, at.x),
                           correlation.at<float>(at.y, at.x + 1));
  double dy = 0;
  if (at.y > 0 && at.y < correlation.rows - 1) {
    dy = ParabolaPeak(correlation.at<float>(at.y - 1, at.x), correlation.at<float>(at.y, at.x),
                      correlation.at<float>(at.y + 1, at.x));
  }
  // The template's corner (x0, y0) of b lies at (sx0 + x, y) of a.
  out->tx_px = x0 - (sx0 + at.x + dx);
  out->ty_px = y0 - (at.y + dy);
  out->method = RegistrationMethod::kEdges;
  return true;
}

ShotRegistration RegisterShots(const ProjectedShot& a, const perception::FeatureSet& features_a,
                               const ProjectedShot& b, const perception::FeatureSet& features_b,
                               double reported_pan_rad, const ShotRegistrationOptions& options) {
  options.Check();
  ShotRegistration result;
  result.reported_pan_rad = reported_pan_rad;
  const double expected_tx_px = a.focal_length_px * reported_pan_rad;
  if (RegisterByFeatures(a, features_a, b, features_b, expected_tx_px, options, &result)) return result;
  if (RegisterByEdges(a, b, expected_tx_px, options, &result)) return result;
  // (iii) t_x = f phi, t_y = 0.
  result.method = RegistrationMethod::kPanTilt;
  result.tx_px = expected_tx_px;
  result.ty_px = 0;
  return result;
}

}  // namespace robotd::navigation
