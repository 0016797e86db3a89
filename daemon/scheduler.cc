#include "daemon/scheduler.h"

#include <chrono>

#include "core/logging.h"

namespace robotd {

nlohmann::json ToJson(const SchedulerStats& s) {
  return {{"frames_seen", s.frames_seen},       {"frames_processed", s.frames_processed},
          {"frames_dropped", s.frames_dropped}, {"deadline_misses", s.deadline_misses},
          {"camera_errors", s.camera_errors},   {"latency_ms", {{"p50", s.latency_p50_ms}, {"p90", s.latency_p90_ms}, {"p99", s.latency_p99_ms}}},
          {"processing_ms", {{"p50", s.processing_p50_ms}, {"p99", s.processing_p99_ms}}},
          {"budget_ms", s.budget_ms},           {"last_sequence", s.last_sequence}};
}

Scheduler::Scheduler(SchedulerOptions options, drivers::Camera& camera, std::shared_ptr<Clock> clock,
                     FrameProcessor processor)
    : options_(options), camera_(camera), clock_(std::move(clock)), processor_(std::move(processor)) {}

Scheduler::~Scheduler() { Stop(); }

void Scheduler::Start() {
  stop_.store(false);
  heartbeat_.SetRunning(true);
  thread_ = std::thread([this] { Loop(); });
}

void Scheduler::Stop() {
  stop_.store(true);
  if (thread_.joinable()) thread_.join();
  heartbeat_.SetRunning(false);
}

SchedulerStats Scheduler::Stats() const {
  std::lock_guard lock(mutex_);
  SchedulerStats stats = stats_;
  stats.latency_p50_ms = latency_ms_.Percentile(0.5);
  stats.latency_p90_ms = latency_ms_.Percentile(0.9);
  stats.latency_p99_ms = latency_ms_.Percentile(0.99);
  stats.processing_p50_ms = processing_ms_.Percentile(0.5);
  stats.processing_p99_ms = processing_ms_.Percentile(0.99);
  return stats;
}

void Scheduler::Loop() {
  auto log = Logger("scheduler");
  const drivers::CameraInfo info = camera_.Info();
  const double period_s = info.rate_hz > 0 ? 1.0 / info.rate_hz : 0.1;
  const double budget_ms = options_.frame_budget_ms > 0 ? options_.frame_budget_ms : period_s * 1000;
  {
    std::lock_guard lock(mutex_);
    stats_.budget_ms = budget_ms;
  }
  // Grab waits at most this long, so the loop notices Stop() and keeps its heartbeat fresh.
  const Seconds grab_timeout(std::min(0.25, 2 * period_s));
  bool camera_ok = true;
  bool have_sequence = false;
  uint64_t last_sequence = 0;
  while (!stop_.load()) {
    heartbeat_.Beat();
    std::optional<drivers::Frame> frame;
    try {
      if (!camera_ok) {
        camera_.Close();
        camera_.Open();
        camera_ok = true;
        log->info("camera {} reopened", camera_.Kind());
      }
      frame = camera_.Grab(grab_timeout);
    } catch (const std::exception& error) {
      if (camera_ok) log->error("camera {}: {}", camera_.Kind(), error.what());
      camera_ok = false;
      {
        std::lock_guard lock(mutex_);
        ++stats_.camera_errors;
      }
      // Sleep in short steps so Stop() is honoured quickly.
      const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(options_.reopen_delay_s);
      while (!stop_.load() && std::chrono::steady_clock::now() < until) {
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
        heartbeat_.Beat();
      }
      continue;
    }
    if (!frame) continue;
    const auto started = std::chrono::steady_clock::now();
    processor_(*frame);
    const double processing_ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - started).count();
    const double latency_ms = (clock_->Now() - frame->timestamp).count() * 1000;
    std::lock_guard lock(mutex_);
    ++stats_.frames_seen;
    ++stats_.frames_processed;
    if (have_sequence && frame->sequence > last_sequence + 1) stats_.frames_dropped += frame->sequence - last_sequence - 1;
    if (processing_ms > budget_ms) ++stats_.deadline_misses;
    have_sequence = true;
    last_sequence = frame->sequence;
    stats_.last_sequence = frame->sequence;
    latency_ms_.Add(latency_ms);
    processing_ms_.Add(processing_ms);
  }
}

}  // namespace robotd
