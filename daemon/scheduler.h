#pragma once
// The frame loop: takes the newest camera frame each period, runs the per-frame work within the
// frame budget, and measures what happened (frames seen, processed, dropped, deadline misses,
// latency). The recognizers plug in as the FrameProcessor; until they exist the processor only
// computes the cheap image attributes the method selector will use. Frames come from the camera
// feed's mailbox (daemon/camera_feed.h), which also reports camera faults; the scheduler never
// touches the camera itself.
#include <cstdint>
#include <functional>
#include <mutex>
#include <nlohmann/json.hpp>

#include "core/loop_thread.h"
#include "daemon/latency_stats.h"
#include "daemon/frame_mailbox.h"
#include "drivers/camera.h"

namespace robotd {

struct SchedulerOptions {
  double frame_budget_ms = 0;  // processing budget per frame; 0: one camera period

  // Throws std::invalid_argument naming the field (core/options_check.h).
  void Check() const;
};

struct SchedulerStats {
  uint64_t frames_seen = 0;       // frames grabbed from the camera
  uint64_t frames_processed = 0;  // frames the processor ran on
  uint64_t frames_dropped = 0;    // frames the camera produced that the loop never saw (sequence gaps)
  uint64_t deadline_misses = 0;   // frames whose processing exceeded the budget
  uint64_t camera_errors = 0;     // failed grabs, from the camera feed (Daemon fills it in)
  double latency_p50_ms = 0, latency_p90_ms = 0, latency_p99_ms = 0;  // exposure to end of processing
  double processing_p50_ms = 0, processing_p99_ms = 0;
  double budget_ms = 0;
  uint64_t last_sequence = 0;
};
nlohmann::json ToJson(const SchedulerStats& stats);

using FrameProcessor = std::function<void(const drivers::Frame&)>;

class Scheduler {
 public:
  // `camera` gives the nominal rate (the budget, read at Start) and is never grabbed from;
  // `frames` is the scheduler's mailbox of the camera feed.
  Scheduler(SchedulerOptions options, const drivers::Camera& camera, FrameMailbox& frames,
            std::shared_ptr<Clock> clock, FrameProcessor processor);
  ~Scheduler();
  void Start();
  void Stop();
  SchedulerStats Stats() const;
  const Heartbeat& heartbeat() const { return loop_.heartbeat(); }

 private:
  void Step();  // one frame and its processing
  SchedulerOptions options_;
  const drivers::Camera& camera_;
  FrameMailbox& frames_;
  std::shared_ptr<Clock> clock_;
  FrameProcessor processor_;
  // Set by Start() for the loop: from the camera's nominal rate.
  double budget_ms_ = 0;
  Seconds wait_timeout_{0.1};
  bool have_sequence_ = false;
  uint64_t last_sequence_ = 0;
  mutable std::mutex mutex_;
  SchedulerStats stats_;
  SlidingPercentiles latency_ms_;
  SlidingPercentiles processing_ms_;
  LoopThread loop_{"scheduler"};
};

}  // namespace robotd
