#include "tools/soak/soak_verdict.h"

#include <algorithm>
#include <cstdio>

#include "core/options_check.h"
#include "core/statistics.h"

namespace robotd::tools::soak {
namespace {

std::string Format(const char* format, double a, double b, double c = 0) {
  char text[256];
  std::snprintf(text, sizeof(text), format, a, b, c);
  return text;
}

LatencyFigures FiguresBetween(const std::vector<TimedValue>& samples, double from_s, double to_s) {
  std::vector<double> values;
  for (const TimedValue& sample : samples) {
    if (sample.t_s >= from_s && sample.t_s < to_s) values.push_back(sample.value);
  }
  return {Percentile(values, 0.5), Percentile(values, 0.99), values.size()};
}

}  // namespace

void SoakBounds::Check() const {
  OptionsCheck("SoakBounds")
      .Positive("max_rss_slope_mib_per_10min", max_rss_slope_mib_per_10min)
      .AtLeast("max_latency_ratio", max_latency_ratio, 1)
      .AtLeast("latency_slack_ms", latency_slack_ms, 0);
}

double SlopePerSecond(const std::vector<TimedValue>& samples) {
  if (samples.size() < 2) return 0;
  double mean_t = 0, mean_v = 0;
  for (const TimedValue& s : samples) {
    mean_t += s.t_s;
    mean_v += s.value;
  }
  mean_t /= static_cast<double>(samples.size());
  mean_v /= static_cast<double>(samples.size());
  double covariance = 0, variance = 0;
  for (const TimedValue& s : samples) {
    covariance += (s.t_s - mean_t) * (s.value - mean_v);
    variance += (s.t_s - mean_t) * (s.t_s - mean_t);
  }
  return variance > 0 ? covariance / variance : 0;
}

SoakVerdict JudgeSoak(const std::vector<TimedValue>& rss, const std::vector<TimedValue>& latency,
                      double duration_s, const SoakBounds& bounds) {
  bounds.Check();
  SoakVerdict verdict;
  const double fifth = duration_s / 5;
  std::vector<TimedValue> after_warm_up;
  for (const TimedValue& sample : rss) {
    if (sample.t_s >= fifth) after_warm_up.push_back(sample);
    verdict.rss_max_mib = std::max(verdict.rss_max_mib, sample.value);
  }
  if (after_warm_up.size() < 3) {
    verdict.problems.push_back("too few memory samples after the first fifth to judge a trend");
  } else {
    verdict.rss_first_mib = after_warm_up.front().value;
    verdict.rss_last_mib = after_warm_up.back().value;
    verdict.rss_slope_mib_per_10min = SlopePerSecond(after_warm_up) * 600;
    if (verdict.rss_slope_mib_per_10min > bounds.max_rss_slope_mib_per_10min) {
      verdict.problems.push_back(Format("memory grows: RSS slope %.1f MiB per 10 min (bound %.1f)",
                                        verdict.rss_slope_mib_per_10min, bounds.max_rss_slope_mib_per_10min));
    }
  }
  verdict.first_fifth = FiguresBetween(latency, 0, fifth);
  verdict.last_fifth = FiguresBetween(latency, duration_s - fifth, duration_s + 1e9);
  if (verdict.first_fifth.samples < 5 || verdict.last_fifth.samples < 5) {
    verdict.problems.push_back("too few latency samples in the first or the last fifth");
    return verdict;
  }
  auto judge = [&](const char* name, double first_ms, double last_ms) {
    const double bound = bounds.max_latency_ratio * first_ms + bounds.latency_slack_ms;
    if (last_ms > bound) {
      verdict.problems.push_back(
          std::string("latency grows: ") + name +
          Format(" %.1f ms in the last fifth, %.1f in the first (bound %.1f)", last_ms, first_ms, bound));
    }
  };
  judge("p50", verdict.first_fifth.p50_ms, verdict.last_fifth.p50_ms);
  judge("p99", verdict.first_fifth.p99_ms, verdict.last_fifth.p99_ms);
  return verdict;
}

}  // namespace robotd::tools::soak
