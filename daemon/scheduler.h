#pragma once
// The frame loop (DESIGN.md "Data flow" 2): takes the newest camera frame each period, asks the
// method policy what to run on it (or why not), and hands it to an idle worker of a fixed pool,
// never to a queue. Each frame has a deadline (exposure + the frame budget); per-method, per-scale
// moving averages of the measured cost decide whether the work fits at full size, fits only on a
// reduced frame, or cannot fit and is skipped. When every frame would be skipped, one is still run
// now and then at the smallest scale (a probe), so the estimate follows a recognizer that became
// faster again; a probe that misses its deadline counts as a miss. Results go to a sink (the
// `detections` stream); one-shot requests (`recognize`) get their own callback.
//
// Frames come from the camera feed's mailbox (daemon/camera_feed.h); the scheduler never touches
// the camera itself.
#include <chrono>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "core/loop_thread.h"
#include "daemon/frame_mailbox.h"
#include "daemon/frame_work.h"
#include "daemon/latency_stats.h"
#include "drivers/camera.h"
#include "perception/method_selection/method_selector.h"

namespace robotd {

struct SchedulerOptions {
  // Exposure-to-result deadline of a frame, milliseconds; 0: two camera periods (issue 15's p99
  // latency target).
  double frame_budget_ms = 0;
  // Recognition threads; 0: cores - 1, at least 1 (one core stays free for the camera feed, the
  // navigator and the server; the daemon runs OpenCV single-threaded, see daemon.cc).
  int workers = 0;
  // Smallest frame reduction tried before a frame is skipped (ours: half size still finds the
  // default world's posters from the room's middle).
  double min_scale = 0.5;
  // Weight of the newest sample in the moving averages of stage costs (ours: ~5 frames of memory).
  double cost_smoothing = 0.2;
  // Estimates go stale: while every frame is skipped for its deadline, one is run at min_scale
  // this often, seconds; while frames run reduced, one is run a scale larger when that scale was
  // last measured longer ago than this (a recognizer that became faster, a load that went away).
  double probe_period_s = 1.0;
  // Workers run this much nicer than the daemon's loops, so the camera feed, the navigator's
  // panorama shots and the server preempt recognition (ours; 0 = same priority).
  int worker_nice = 5;
  // The method selector's table (robotd-selector train; docs/method_selector.md), absolute; empty:
  // every frame the policy lets through runs the policy's method. Loaded at Start; a missing or
  // corrupt table leaves the fixed policy on, with a warning and the reason in the stats.
  std::filesystem::path selector_table;

  // Throws std::invalid_argument naming the field (core/options_check.h).
  void Check() const;
};

// cores - 1, at least 1.
int DefaultWorkerCount();

// What the policy decides for a frame: a method, or none and why ("navigation", "no_models").
struct MethodChoice {
  std::string method;
  std::string skip_reason;
};
// `one_shot`: for a `recognize` request (which runs even while, e.g., navigation pauses the rest).
using MethodPolicy = std::function<MethodChoice(const drivers::Frame& frame, bool one_shot)>;
// Called on the worker's thread for every frame processed (not for one-shots).
using FrameResultSink =
    std::function<void(const drivers::Frame& frame, const WorkPlan& plan, const FrameWorkResult& result)>;
// A one-shot's answer: the result, or `error` non-empty.
using OneShotCallback = std::function<void(const drivers::Frame& frame, const WorkPlan& plan,
                                           const FrameWorkResult& result, const std::string& error)>;

struct PercentileSummary {
  double p50 = 0, p95 = 0, p99 = 0;
};

// The method selector's part (thesis ch. 7): stream frames it discarded (also counted as skipped,
// reason "selector"), the methods it chose, and its own cost per frame on the loop thread.
struct SelectorStats {
  bool active = false;
  std::string table;     // the file, as configured
  std::string error;     // why the table is not used (missing, corrupt); empty when active or unset
  std::string describe;  // "MSE 10x10, 12 x 12 x 12 cells"
  uint64_t decisions = 0, discarded = 0;
  std::map<std::string, uint64_t> chosen;  // "sift", "vt": stage-2 choices
  PercentileSummary cpu_ms;                // attributes + table look-up, thread CPU time
  double mean_cpu_ms = 0;
};

struct SchedulerStats {
  uint64_t frames_seen = 0;       // frames the loop took from its mailbox
  uint64_t frames_processed = 0;  // frames a worker ran on (downscaled ones included)
  uint64_t frames_downscaled = 0;
  uint64_t frames_skipped = 0;  // by the policy (reasons in skip_reasons)
  // Frames not processed for lack of time: the camera produced them but the loop never saw them
  // (sequence gaps), no worker was idle, or the cost estimate said the deadline could not be met.
  uint64_t frames_dropped = 0;
  uint64_t dropped_unseen = 0, dropped_busy = 0, dropped_deadline = 0;
  uint64_t probes = 0;           // frames run at min_scale although the estimate said they miss
  uint64_t deadline_misses = 0;  // processed frames whose result came after the deadline
  uint64_t errors = 0;           // worker exceptions
  uint64_t one_shots = 0;        // `recognize` requests answered
  uint64_t camera_errors = 0;    // failed grabs, from the camera feed (Daemon fills it in)
  std::map<std::string, uint64_t> skip_reasons;
  std::map<std::string, uint64_t> methods;            // frames processed per method
  PercentileSummary latency_ms;                       // exposure to result (end to end)
  PercentileSummary processing_ms;                    // a worker's time on one frame
  std::map<std::string, PercentileSummary> stage_ms;  // per stage ("sift.features", ...)
  std::map<std::string, double> cost_estimate_ms;     // moving average per "<method>@<scale>"
  int workers = 0;
  int busy_workers = 0;
  double worker_utilisation = 0;  // busy time / (workers x time since start), 0..1
  double budget_ms = 0;
  uint64_t last_sequence = 0;
  SelectorStats selector;
};
nlohmann::json ToJson(const SchedulerStats& stats);

class Scheduler {
 public:
  // `camera` gives the nominal rate (the budget, read at Start) and is never grabbed from;
  // `frames` is the scheduler's mailbox of the camera feed. `make_worker` is called once per
  // worker thread, at Start.
  Scheduler(SchedulerOptions options, const drivers::Camera& camera, FrameMailbox& frames,
            std::shared_ptr<Clock> clock, MethodPolicy policy, FrameWorkerFactory make_worker,
            FrameResultSink sink);
  ~Scheduler();
  // Reads the configured selector table now, before Start, for a daemon that must not start
  // without it ([recognition] models_required); throws what MethodSelector::Read throws. Start
  // then uses this table instead of reading the file again.
  void LoadSelectorBeforeStart();
  void Start();
  void Stop();
  SchedulerStats Stats() const;
  const Heartbeat& heartbeat() const { return loop_.heartbeat(); }

  // Runs once on the next camera frame (`image` empty) or on `image` (a client's file, exposed
  // "now"), at full size, on the next idle worker; `done` is called exactly once (from a worker
  // or the loop thread), with an error when nothing could run within `timeout`. False (and no
  // call) when too many requests are pending.
  bool RecognizeOnce(cv::Mat image, std::chrono::duration<double> timeout, OneShotCallback done);

 private:
  struct Job {
    SharedFrame frame;
    WorkPlan plan;
    Seconds deadline{0};
    bool probe = false;
    OneShotCallback one_shot;  // set for a `recognize` request
  };
  struct Worker {
    std::unique_ptr<FrameWorker> impl;
    std::optional<Job> job;  // guarded by mutex_
    bool niced = false;      // its own thread only
    std::unique_ptr<LoopThread> loop;
  };
  struct PendingShot {
    cv::Mat image;  // empty: the next camera frame
    std::chrono::steady_clock::time_point expires;
    OneShotCallback done;
  };

  void Step();  // one frame: account, decide, dispatch
  // The selector's verdict on a stream frame the policy let through: `choice` keeps its method or
  // takes the selector's (policy "both"), or is emptied with skip reason "selector". Loop thread.
  void ApplySelector(const drivers::Frame& frame, MethodChoice& choice);
  void WorkerStep(Worker& worker);
  void DispatchOneShots(const SharedFrame& frame);  // mutex_ not held
  Worker* IdleWorker();                             // mutex_ held
  // The plan that fits `remaining_ms`, or nullopt; mutex_ held.
  std::optional<double> FittingScale(const std::string& method, double remaining_ms) const;
  double EstimateMs(const std::string& method, double scale) const;  // mutex_ held; 0: unknown
  std::vector<double> Scales() const;

  SchedulerOptions options_;
  const drivers::Camera& camera_;
  FrameMailbox& frames_;
  std::shared_ptr<Clock> clock_;
  MethodPolicy policy_;
  FrameWorkerFactory make_worker_;
  FrameResultSink sink_;
  // Set by Start() for the loop: from the camera's nominal rate.
  double budget_ms_ = 0;
  Seconds wait_timeout_{0.1};
  bool have_sequence_ = false;  // loop thread only
  uint64_t last_sequence_ = 0;
  std::vector<std::unique_ptr<Worker>> workers_;                // fixed between Start and Stop
  std::shared_ptr<const perception::MethodSelector> selector_;  // set at Start; null: fixed policy
  std::shared_ptr<const perception::MethodSelector> loaded_selector_;  // by LoadSelectorBeforeStart

  mutable std::mutex mutex_;
  SchedulerStats stats_;
  std::vector<PendingShot> pending_shots_;
  std::map<std::string, double> cost_ms_;  // "<method>@<scale>" -> moving average
  std::map<std::string, std::chrono::steady_clock::time_point> measured_at_;  // same keys: last sample
  SlidingPercentiles latency_ms_;
  SlidingPercentiles processing_ms_;
  std::map<std::string, SlidingPercentiles> stage_ms_;
  SlidingPercentiles selector_cpu_ms_{256};
  double selector_total_cpu_ms_ = 0;
  double busy_ms_ = 0;
  std::chrono::steady_clock::time_point started_;
  std::chrono::steady_clock::time_point last_probe_;
  LoopThread loop_{"scheduler"};
};

}  // namespace robotd
