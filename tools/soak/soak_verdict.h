#pragma once
// Whether a soak run stayed flat (issue 17): the daemon's resident memory must not trend upwards
// and its reply latency must not grow from the start of the run to its end. Pure: samples in, a
// verdict out, so the bounds are testable without a daemon.
#include <string>
#include <vector>

namespace robotd::tools::soak {

struct TimedValue {
  double t_s = 0;    // since the measured part of the run began
  double value = 0;  // MiB for memory, ms for latency
};

struct SoakBounds {
  // Resident memory may trend by at most this much per 10 minutes (least-squares slope over the run
  // after its first fifth, the warm-up: first goals, first localization). 8 MiB per 10 min is a
  // few hundred KiB per goto; allocator noise on a 2-minute run stays well under it.
  double max_rss_slope_mib_per_10min = 8;
  // The last fifth's p50 and p99 may be at most this many times the first fifth's, plus the slack.
  double max_latency_ratio = 2;
  // Milliseconds added to the ratio's bound: on a shared machine millisecond jitter of the
  // scheduler is not a trend (a status reply takes about a millisecond).
  double latency_slack_ms = 25;

  // Throws std::invalid_argument naming the field.
  void Check() const;
};

struct LatencyFigures {
  double p50_ms = 0, p99_ms = 0;
  size_t samples = 0;
};

struct SoakVerdict {
  double rss_slope_mib_per_10min = 0;
  double rss_first_mib = 0, rss_last_mib = 0, rss_max_mib = 0;
  LatencyFigures first_fifth, last_fifth;
  std::vector<std::string> problems;  // empty: flat
  bool flat() const { return problems.empty(); }
};

// Least-squares slope of value over t_s (per second); 0 for fewer than two distinct times.
double SlopePerSecond(const std::vector<TimedValue>& samples);

// `rss` sampled every few seconds, `latency` one value per request, over a run of `duration_s`.
SoakVerdict JudgeSoak(const std::vector<TimedValue>& rss, const std::vector<TimedValue>& latency,
                      double duration_s, const SoakBounds& bounds);

}  // namespace robotd::tools::soak
