#pragma once
// The frame loop: takes the newest camera frame each period, runs the per-frame work within the
// frame budget, and measures what happened (frames seen, processed, dropped, deadline misses,
// latency). The recognizers plug in as the FrameProcessor; until they exist the processor only
// computes the cheap image attributes the method selector will use.
#include <atomic>
#include <cstdint>
#include <functional>
#include <mutex>
#include <thread>

#include <nlohmann/json.hpp>

#include "daemon/heartbeat.h"
#include "daemon/latency_stats.h"
#include "drivers/camera.h"

namespace robotd {

struct SchedulerOptions {
  double frame_budget_ms = 0;  // processing budget per frame; 0: one camera period
  double reopen_delay_s = 1.0;  // wait between attempts to reopen a failed camera
};

struct SchedulerStats {
  uint64_t frames_seen = 0;       // frames grabbed from the camera
  uint64_t frames_processed = 0;  // frames the processor ran on
  uint64_t frames_dropped = 0;    // frames the camera produced that the loop never saw (sequence gaps)
  uint64_t deadline_misses = 0;   // frames whose processing exceeded the budget
  uint64_t camera_errors = 0;
  double latency_p50_ms = 0, latency_p90_ms = 0, latency_p99_ms = 0;  // exposure to end of processing
  double processing_p50_ms = 0, processing_p99_ms = 0;
  double budget_ms = 0;
  uint64_t last_sequence = 0;
};
nlohmann::json ToJson(const SchedulerStats& stats);

using FrameProcessor = std::function<void(const drivers::Frame&)>;

class Scheduler {
 public:
  Scheduler(SchedulerOptions options, drivers::Camera& camera, std::shared_ptr<Clock> clock, FrameProcessor processor);
  ~Scheduler();
  void Start();
  void Stop();
  SchedulerStats Stats() const;
  const Heartbeat& heartbeat() const { return heartbeat_; }

 private:
  void Loop();
  SchedulerOptions options_;
  drivers::Camera& camera_;
  std::shared_ptr<Clock> clock_;
  FrameProcessor processor_;
  std::atomic<bool> stop_{false};
  mutable std::mutex mutex_;
  SchedulerStats stats_;
  SlidingPercentiles latency_ms_;
  SlidingPercentiles processing_ms_;
  Heartbeat heartbeat_{"scheduler"};
  std::thread thread_;
};

}  // namespace robotd
