#include "perception/sift_recognition/hypothesis_heuristics.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numeric>
#include <opencv2/imgproc.hpp>
#include <unordered_map>

#include "core/enum_names.h"
#include "core/options_check.h"

namespace robotd::perception {
namespace {

cv::Point2d Centroid(const std::vector<cv::Point2d>& polygon) {
  cv::Point2d sum(0, 0);
  for (const cv::Point2d& p : polygon) sum += p;
  return polygon.empty() ? sum : sum * (1.0 / polygon.size());
}

double Diagonal(const std::vector<cv::Point2d>& polygon) {
  if (polygon.empty()) return 0;
  double min_x = polygon[0].x, max_x = min_x, min_y = polygon[0].y, max_y = min_y;
  for (const cv::Point2d& p : polygon) {
    min_x = std::min(min_x, p.x), max_x = std::max(max_x, p.x);
    min_y = std::min(min_y, p.y), max_y = std::max(max_y, p.y);
  }
  return std::hypot(max_x - min_x, max_y - min_y);
}

cv::Rect2d BoundingBox(const std::vector<cv::Point2d>& polygon) {
  if (polygon.empty()) return {};
  double min_x = polygon[0].x, max_x = min_x, min_y = polygon[0].y, max_y = min_y;
  for (const cv::Point2d& p : polygon) {
    min_x = std::min(min_x, p.x), max_x = std::max(max_x, p.x);
    min_y = std::min(min_y, p.y), max_y = std::max(max_y, p.y);
  }
  return {min_x, min_y, max_x - min_x, max_y - min_y};
}

}  // namespace

std::string_view HeuristicVerdictName(HeuristicVerdict verdict) {
  static constexpr EnumName<HeuristicVerdict> kNames[] = {
      {HeuristicVerdict::kPlausible, "plausible"},
      {HeuristicVerdict::kMirrored, "mirrored"},
      {HeuristicVerdict::kScaleRatio, "x/y scale ratio"},
      {HeuristicVerdict::kScaleRange, "scale range"},
      {HeuristicVerdict::kTooSmall, "too small"},
      {HeuristicVerdict::kTooLarge, "too large"},
      {HeuristicVerdict::kSelfCrossing, "self-crossing outline"},
      {HeuristicVerdict::kRepeated, "repeated object"}};
  return NameIn(kNames, verdict);
}

void HeuristicOptions::Check() const {
  OptionsCheck("HeuristicOptions")
      .InRange("min_axis_scale_ratio", min_axis_scale_ratio, 0, 1)
      .AtLeast("min_box_side_px", min_box_side_px, 0)
      .Positive("max_box_area_fraction", max_box_area_fraction)
      .Positive("min_scale", min_scale)
      .AtLeast("max_scale", max_scale, min_scale)
      .AtLeast("min_center_distance_fraction", min_center_distance_fraction, 0)
      .InRange("max_overlap_fraction", max_overlap_fraction, 0, 1);
}

HeuristicVerdict CheckPosePlausibility(const cv::Matx23d& a, std::span<const cv::Point2f> outline,
                                       cv::Size frame_size, const HeuristicOptions& options) {
  options.Check();
  const double det = a(0, 0) * a(1, 1) - a(0, 1) * a(1, 0);
  if (!(det > 0)) return HeuristicVerdict::kMirrored;
  const double scale_x = std::hypot(a(0, 0), a(1, 0)), scale_y = std::hypot(a(0, 1), a(1, 1));
  if (std::min(scale_x, scale_y) < options.min_axis_scale_ratio * std::max(scale_x, scale_y))
    return HeuristicVerdict::kScaleRatio;
  const double scale = std::sqrt(det);
  if (scale < options.min_scale || scale > options.max_scale) return HeuristicVerdict::kScaleRange;
  std::vector<cv::Point2f> projected;
  for (const cv::Point2f& p : outline)
    projected.emplace_back(static_cast<float>(a(0, 0) * p.x + a(0, 1) * p.y + a(0, 2)),
                           static_cast<float>(a(1, 0) * p.x + a(1, 1) * p.y + a(1, 2)));
  const cv::Rect2f box = cv::boundingRect(projected);
  if (box.width < options.min_box_side_px || box.height < options.min_box_side_px)
    return HeuristicVerdict::kTooSmall;
  if (static_cast<double>(box.width) * box.height > options.max_box_area_fraction * frame_size.area())
    return HeuristicVerdict::kTooLarge;
  // An affine map keeps a convex outline convex; a non-convex result means a broken outline.
  if (projected.size() >= 3 && !cv::isContourConvex(projected)) return HeuristicVerdict::kSelfCrossing;
  return HeuristicVerdict::kPlausible;
}

std::vector<int> SuppressRepeatedObjects(std::span<const PlacedHypothesis> hypotheses,
                                         const HeuristicOptions& options) {
  options.Check();
  std::vector<int> order(hypotheses.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](int a, int b) { return hypotheses[a].strength > hypotheses[b].strength; });
  std::vector<int> kept;
  for (int candidate : order) {
    const PlacedHypothesis& h = hypotheses[candidate];
    const cv::Point2d center = Centroid(h.outline);
    bool repeated = false;
    for (int k : kept) {
      const PlacedHypothesis& other = hypotheses[k];
      if (other.object != h.object) continue;
      const double limit =
          options.min_center_distance_fraction * std::min(Diagonal(h.outline), Diagonal(other.outline));
      const cv::Rect2d box = BoundingBox(h.outline);
      const double inside = box.area() > 0 ? (box & BoundingBox(other.outline)).area() / box.area() : 1.0;
      if (cv::norm(center - Centroid(other.outline)) < limit || inside > options.max_overlap_fraction) {
        repeated = true;
        break;
      }
    }
    if (!repeated) kept.push_back(candidate);
  }
  return kept;
}

size_t DistinctFrameLocations(std::span<const PointCorrespondence> points, std::span<const int> indices,
                              double radius_px, size_t enough) {
  const bool merge = radius_px > 0;
  // Cells of radius_px: a point within the radius of a counted one is in its 3x3 neighbourhood.
  // Keys may collide (distances are checked), and cell numbers are clamped, so any finite input
  // is safe.
  std::unordered_map<uint64_t, std::vector<cv::Point2d>> cells;
  const auto cell_of = [&](double v) {
    return static_cast<int64_t>(std::clamp(std::floor(v / radius_px), -1e15, 1e15));
  };
  const auto key = [](int64_t cx, int64_t cy) {
    return static_cast<uint64_t>(cx) * 0x9E3779B97F4A7C15ULL ^ static_cast<uint64_t>(cy);
  };
  size_t count = 0;
  for (int i : indices) {
    if (count >= enough) break;
    const cv::Point2d p = points[static_cast<size_t>(i)].frame;
    if (!std::isfinite(p.x) || !std::isfinite(p.y)) continue;
    if (!merge) {
      ++count;
      continue;
    }
    const int64_t cx = cell_of(p.x), cy = cell_of(p.y);
    bool seen = false;
    for (int64_t dx = -1; dx <= 1 && !seen; ++dx)
      for (int64_t dy = -1; dy <= 1 && !seen; ++dy) {
        const auto found = cells.find(key(cx + dx, cy + dy));
        if (found == cells.end()) continue;
        for (const cv::Point2d& q : found->second)
          if (cv::norm(p - q) < radius_px) seen = true;
      }
    if (seen) continue;
    cells[key(cx, cy)].push_back(p);
    ++count;
  }
  return count;
}

std::vector<int> AgreeingFrames(const cv::Matx23d& affine, std::span<const std::pair<cv::Matx22f, cv::Matx22f>> frames,
                                double max_orientation_error_rad, double max_scale_error_factor) {
  const cv::Matx22d a(affine(0, 0), affine(0, 1), affine(1, 0), affine(1, 1));
  const double max_log_scale = std::log(max_scale_error_factor);
  std::vector<int> agreeing;
  for (size_t i = 0; i < frames.size(); ++i) {
    const auto& [model, frame] = frames[i];
    const cv::Matx22d observed(frame);
    if (!(cv::determinant(observed) > 0)) continue;
    // What is left of the pose after the frame feature's own frame: the identity for a perfect
    // match. Its angle is that of the nearest rotation (polar decomposition), which for an
    // anisotropic pose lies between the mappings of a direction (A) and of a gradient (A^-T).
    const cv::Matx22d residual = observed.inv() * a * cv::Matx22d(model);
    const double det = cv::determinant(residual);
    if (!(det > 0)) continue;
    const double angle_error =
        std::abs(std::atan2(residual(1, 0) - residual(0, 1), residual(0, 0) + residual(1, 1)));
    const double log_scale_error = 0.5 * std::abs(std::log(det));
    if (angle_error <= max_orientation_error_rad && log_scale_error <= max_log_scale)
      agreeing.push_back(static_cast<int>(i));
  }
  return agreeing;
}

}  // namespace robotd::perception
