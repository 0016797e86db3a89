#include "navigation/homing_evaluation/grid_homing_score.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace robotd::navigation {

double AngularErrorRad(double a_rad, double b_rad) {
  const double difference = std::abs(std::remainder(a_rad - b_rad, 2 * M_PI));
  return std::min(difference, 2 * M_PI - difference);
}

std::vector<GridHomeVector> HomeVectorsOnGrid(const std::vector<GridAlv>& grid) {
  std::vector<GridHomeVector> vectors;
  vectors.reserve(grid.size() * (grid.size() > 0 ? grid.size() - 1 : 0));
  for (size_t home = 0; home < grid.size(); ++home) {
    const HomeAlv home_alv{grid[home].alv, grid[home].heading_rad, {}};
    for (size_t current = 0; current < grid.size(); ++current) {
      if (current == home) continue;
      GridHomeVector vector;
      vector.current = static_cast<int>(current);
      vector.home = static_cast<int>(home);
      const cv::Point2d to_home = grid[home].position_m - grid[current].position_m;
      vector.true_rad = std::atan2(to_home.y, to_home.x);
      vector.valid = grid[current].alv.feature_count > 0 && grid[home].alv.feature_count > 0;
      const HomeVector robot = ComputeHomeVector(grid[current].alv, home_alv,
                                                 {AlignmentSource::kHeading, grid[current].heading_rad});
      vector.estimated_rad = WrapAngle(robot.direction_rad() + grid[current].heading_rad);
      vector.error_rad = vector.valid ? AngularErrorRad(vector.estimated_rad, vector.true_rad) : M_PI / 2;
      vectors.push_back(vector);
    }
  }
  return vectors;
}

GridHomingScore ScoreHomingGrid(const std::vector<GridHomeVector>& vectors, int panoramas) {
  GridHomingScore score;
  score.panoramas = panoramas;
  score.pairs = static_cast<int>(vectors.size());
  if (vectors.empty()) return score;
  std::vector<double> errors_deg;
  std::vector<double> home_sum(panoramas, 0.0);
  std::vector<int> home_count(panoramas, 0);
  for (const GridHomeVector& vector : vectors) {
    const double error_deg = vector.error_rad * 180 / M_PI;
    errors_deg.push_back(error_deg);
    if (!vector.valid) ++score.invalid_pairs;
    home_sum[vector.home] += error_deg;
    ++home_count[vector.home];
    if (error_deg <= 90) score.below_90 += 1;
    if (error_deg <= 10) score.below_10 += 1;
  }
  const double n = static_cast<double>(errors_deg.size());
  double sum = 0;
  for (double e : errors_deg) sum += e;
  score.mean_deg = sum / n;
  double squares = 0;
  for (double e : errors_deg) squares += (e - score.mean_deg) * (e - score.mean_deg);
  score.std_deg = n > 1 ? std::sqrt(squares / (n - 1)) : 0;
  std::sort(errors_deg.begin(), errors_deg.end());
  const size_t middle = errors_deg.size() / 2;
  score.median_deg =
      errors_deg.size() % 2 ? errors_deg[middle] : 0.5 * (errors_deg[middle - 1] + errors_deg[middle]);
  score.score = 1 - sum / (180 * n);  // eq. 4.5 (n here is the number of pairs, n(n-1) of the thesis)
  score.below_90 /= n;
  score.below_10 /= n;
  double best = std::numeric_limits<double>::infinity();
  for (int home = 0; home < panoramas; ++home) {
    if (home_count[home] == 0) continue;
    const double mean = home_sum[home] / home_count[home];
    if (mean < best) {
      best = mean;
      score.best_home = home;
    }
  }
  score.best_home_mean_deg = best;
  return score;
}

}  // namespace robotd::navigation
