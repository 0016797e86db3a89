#pragma once
// The frame loop: takes the newest camera frame each period, runs the per-frame work within the
// frame budget, and measures what happened (frames seen, processed, dropped, deadline misses,
// latency). The recognizers plug in as the FrameProcessor; until they exist the processor only
// computes the cheap image attributes the method selector will use. A camera that fails is the
// driver's to reconnect (drivers/reconnecting_device.h); the loop only counts and reports it.
#include <cstdint>
#include <functional>
#include <mutex>
#include <nlohmann/json.hpp>

#include "core/loop_thread.h"
#include "daemon/latency_stats.h"
#include "drivers/camera.h"

namespace robotd {

struct SchedulerOptions {
  double frame_budget_ms = 0;  // processing budget per frame; 0: one camera period
  double camera_error_pause_s =
      0.1;  // wait after a failed grab (the driver reconnects; this only avoids spinning)

  // Throws std::invalid_argument naming the field (core/options_check.h).
  void Check() const;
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
  const Heartbeat& heartbeat() const { return loop_.heartbeat(); }

 private:
  void Step();  // one grab and its processing
  SchedulerOptions options_;
  drivers::Camera& camera_;
  std::shared_ptr<Clock> clock_;
  FrameProcessor processor_;
  // Set by Start() for the loop: from the camera's nominal rate.
  double budget_ms_ = 0;
  Seconds grab_timeout_{0.1};
  bool camera_ok_ = true;  // loop thread only
  bool have_sequence_ = false;
  uint64_t last_sequence_ = 0;
  mutable std::mutex mutex_;
  SchedulerStats stats_;
  SlidingPercentiles latency_ms_;
  SlidingPercentiles processing_ms_;
  LoopThread loop_{"scheduler"};
};

}  // namespace robotd
