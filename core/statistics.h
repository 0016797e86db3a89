#pragma once
// Order statistics of a sample, for evaluation tools, benchmarks and tests: one definition of
// the median and of a percentile (linear interpolation between the closest ranks, so the median
// of an even count is the mean of the two middle values). NaN for an empty sample.
#include <algorithm>
#include <cmath>
#include <vector>

namespace robotd {

// `fraction` in [0, 1]: 0 the minimum, 0.5 the median, 1 the maximum.
inline double Percentile(std::vector<double> values, double fraction) {
  if (values.empty()) return std::nan("");
  std::sort(values.begin(), values.end());
  const double position = std::clamp(fraction, 0.0, 1.0) * static_cast<double>(values.size() - 1);
  const size_t lower = static_cast<size_t>(std::floor(position));
  const size_t upper = std::min(values.size() - 1, lower + 1);
  return values[lower] + (values[upper] - values[lower]) * (position - static_cast<double>(lower));
}

inline double Median(std::vector<double> values) { return Percentile(std::move(values), 0.5); }

}  // namespace robotd
