#pragma once
// Percentiles over a sliding window of recent samples (a fixed ring: bounded memory).
#include <algorithm>
#include <cstddef>
#include <vector>

namespace robotd {

class SlidingPercentiles {
 public:
  explicit SlidingPercentiles(size_t window = 512) : window_(window) { samples_.reserve(window); }
  void Add(double value) {
    if (samples_.size() < window_) {
      samples_.push_back(value);
    } else {
      samples_[next_] = value;
    }
    next_ = (next_ + 1) % window_;
  }
  // q in [0, 1]; 0 when empty.
  double Percentile(double q) const {
    if (samples_.empty()) return 0;
    std::vector<double> sorted = samples_;
    const size_t rank = std::min(sorted.size() - 1, static_cast<size_t>(q * static_cast<double>(sorted.size())));
    std::nth_element(sorted.begin(), sorted.begin() + static_cast<std::ptrdiff_t>(rank), sorted.end());
    return sorted[rank];
  }
  size_t size() const { return samples_.size(); }

 private:
  size_t window_;
  size_t next_ = 0;
  std::vector<double> samples_;
};

}  // namespace robotd
