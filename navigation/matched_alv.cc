#include "navigation/matched_alv.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <utility>
#include <vector>

namespace robotd::navigation {

void MatchedAlvOptions::Check() const {
  alv.Check();
  match.Check();
  if (min_matches < 2)
    throw std::invalid_argument(fmt::format("MatchedAlvOptions.min_matches: must be >= 2, got {}", min_matches));
  if (!(max_bearing_change_rad > 0 && max_bearing_change_rad <= M_PI)) {
    throw std::invalid_argument(fmt::format("MatchedAlvOptions.max_bearing_change_rad: must be in (0, pi], got {}",
                                            max_bearing_change_rad));
  }
  if (!(consensus_tolerance_rad >= 0 && consensus_tolerance_rad <= M_PI / 4)) {
    throw std::invalid_argument(fmt::format(
        "MatchedAlvOptions.consensus_tolerance_rad: must be in [0, pi/4], got {}", consensus_tolerance_rad));
  }
  if (!(regularization > 0 && regularization <= 1)) {
    throw std::invalid_argument(
        fmt::format("MatchedAlvOptions.regularization: must be in (0, 1], got {}", regularization));
  }
}

namespace {

// An angle wrapped to [0, 2 pi).
double WrapPositive(double angle_rad) { return std::fmod(std::fmod(angle_rad, 2 * M_PI) + 2 * M_PI, 2 * M_PI); }

struct Ray {
  double home_rad;     // bearing from home, home frame
  double current_rad;  // bearing from here, home frame
};

// The arc of home directions one match allows: from u_current counter-clockwise to -u_home when
// that is the short way, else the other way round; [start, start + width], width in [0, pi]
// before the tolerance, plus 2 x tolerance after it.
std::pair<double, double> AllowedArc(const Ray& ray, double tolerance_rad) {
  const double a = ray.current_rad, b = ray.home_rad + M_PI;
  const double ccw = std::remainder(b - a, 2 * M_PI);  // (-pi, pi]: signed short way from a to b
  const double start = ccw >= 0 ? a : b;
  return {start - tolerance_rad, std::abs(ccw) + 2 * tolerance_rad};
}

// The direction (radians) covered by the most arcs: the middle of the first stretch of deepest
// overlap, swept once around the circle.
double DeepestDirection(const std::vector<std::pair<double, double>>& arcs) {
  std::vector<std::pair<double, int>> events;  // angle in [0, 2 pi), +1 enter / -1 leave
  int depth = 0;
  for (const auto& [start, width] : arcs) {
    const double from = WrapPositive(start);
    const double to = from + width;
    events.push_back({from, +1});
    if (to >= 2 * M_PI) {
      ++depth;  // covers angle 0: already inside at the start of the sweep
      events.push_back({to - 2 * M_PI, -1});
    } else {
      events.push_back({to, -1});
    }
  }
  // Enter before leave at equal angles, so touching arcs count as overlapping.
  std::sort(events.begin(), events.end(),
            [](const auto& x, const auto& y) { return x.first < y.first || (x.first == y.first && x.second > y.second); });
  int best = depth;
  double best_from = 0, best_to = events.empty() ? 2 * M_PI : events.front().first;
  for (size_t i = 0; i < events.size(); ++i) {
    depth += events[i].second;
    const double next = i + 1 < events.size() ? events[i + 1].first : 2 * M_PI;
    if (depth > best) {
      best = depth;
      best_from = events[i].first;
      best_to = next;
    }
  }
  return (best_from + best_to) / 2;
}

bool ArcContains(const std::pair<double, double>& arc, double direction_rad) {
  return WrapPositive(direction_rad - arc.first) <= arc.second;
}

}  // namespace

MatchedHomeVector ComputeMatchedHomeVector(const IndexedPlace& current, const IndexedPlace& home,
                                           double current_to_home_yaw_rad, const MatchedAlvOptions& options) {
  options.Check();
  const auto& current_features = current.signature().features;
  const auto& home_features = home.signature().features;
  // Everything in the home panorama's frame; the result is rotated into the current robot frame.
  MatchedHomeVector result;
  std::vector<Ray> rays;
  for (const PlaceMatch& match : MatchPlaces(current, home, options.match)) {
    const PlaceFeature& c = current_features[static_cast<size_t>(match.query)];
    const PlaceFeature& h = home_features[static_cast<size_t>(match.reference)];
    if (!PassesElevationFilter(c, options.alv) || !PassesElevationFilter(h, options.alv)) continue;
    const double bearing_current = c.bearing_rad + current_to_home_yaw_rad;
    const double change = WrapAngle(bearing_current - h.bearing_rad);
    if (std::abs(change) > options.max_bearing_change_rad) continue;
    rays.push_back({h.bearing_rad, h.bearing_rad + change});
  }
  result.matches = static_cast<int>(rays.size());
  if (options.consensus_filter && !rays.empty()) {
    std::vector<std::pair<double, double>> arcs;
    for (const Ray& ray : rays) arcs.push_back(AllowedArc(ray, options.consensus_tolerance_rad));
    const double direction = DeepestDirection(arcs);
    std::vector<Ray> kept;
    for (size_t i = 0; i < rays.size(); ++i) {
      if (ArcContains(arcs[i], direction)) kept.push_back(rays[i]);
    }
    rays = std::move(kept);
  }
  result.consensus = static_cast<int>(rays.size());
  if (result.consensus < options.min_matches) return result;
  cv::Vec2d difference_sum(0, 0);
  cv::Matx22d m_sum = cv::Matx22d::zeros();
  for (const Ray& ray : rays) {
    difference_sum += cv::Vec2d(std::cos(ray.current_rad), std::sin(ray.current_rad)) -
                      cv::Vec2d(std::cos(ray.home_rad), std::sin(ray.home_rad));
    // The projection onto the normal of the mean direction of the two rays.
    const double mid = ray.home_rad + WrapAngle(ray.current_rad - ray.home_rad) / 2;
    const cv::Vec2d u(std::cos(mid), std::sin(mid));
    m_sum += cv::Matx22d::eye() - cv::Matx22d(u[0] * u[0], u[0] * u[1], u[1] * u[0], u[1] * u[1]);
  }
  const double n = static_cast<double>(rays.size());
  cv::Vec2d home_frame = difference_sum * (1.0 / n);
  if (options.correct_anisotropy) {
    cv::Matx22d m = m_sum * (1.0 / n);
    const double ridge = options.regularization * (m(0, 0) + m(1, 1));
    m(0, 0) += ridge;
    m(1, 1) += ridge;
    home_frame = m.inv() * home_frame;
  }
  result.vector.robot_frame = Rotated(home_frame, -current_to_home_yaw_rad);
  result.valid = true;
  return result;
}

}  // namespace robotd::navigation
