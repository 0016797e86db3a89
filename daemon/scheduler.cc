#include "daemon/scheduler.h"

#include <chrono>

#include "core/clock.h"
#include "core/logging.h"
#include "core/options_check.h"

namespace robotd {

nlohmann::json ToJson(const SchedulerStats& s) {
  return {{"frames_seen", s.frames_seen},       {"frames_processed", s.frames_processed},
          {"frames_dropped", s.frames_dropped}, {"deadline_misses", s.deadline_misses},
          {"camera_errors", s.camera_errors},   {"latency_ms", {{"p50", s.latency_p50_ms}, {"p90", s.latency_p90_ms}, {"p99", s.latency_p99_ms}}},
          {"processing_ms", {{"p50", s.processing_p50_ms}, {"p99", s.processing_p99_ms}}},
          {"budget_ms", s.budget_ms},           {"last_sequence", s.last_sequence}};
}

void SchedulerOptions::Check() const {
  OptionsCheck("SchedulerOptions")
      .InRange("frame_budget_ms", frame_budget_ms, 0, 10000);
}

Scheduler::Scheduler(SchedulerOptions options, const drivers::Camera& camera, FrameMailbox& frames,
                     std::shared_ptr<Clock> clock, FrameProcessor processor)
    : options_(options), camera_(camera), frames_(frames), clock_(std::move(clock)), processor_(std::move(processor)) {
  options_.Check();
}

Scheduler::~Scheduler() { Stop(); }

void Scheduler::Start() {
  const drivers::CameraInfo info = camera_.Info();
  const double period_s = info.rate_hz > 0 ? 1.0 / info.rate_hz : 0.1;
  budget_ms_ = options_.frame_budget_ms > 0 ? options_.frame_budget_ms : period_s * 1000;
  // The mailbox wait is at most this long, so the loop notices a stop request and keeps its
  // heartbeat fresh while no frames come.
  wait_timeout_ = Seconds(std::min(0.25, 2 * period_s));
  have_sequence_ = false;
  {
    std::lock_guard lock(mutex_);
    stats_.budget_ms = budget_ms_;
  }
  loop_.Start([this] { Step(); });
}

void Scheduler::Stop() { loop_.Stop(); }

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

void Scheduler::Step() {
  const SharedFrame frame = frames_.TakeNext(wait_timeout_);
  if (!frame) return;
  const auto started = std::chrono::steady_clock::now();
  processor_(*frame);
  const double processing_ms = MillisecondsSince(started);
  const double latency_ms = (clock_->Now() - frame->timestamp).count() * 1000;
  std::lock_guard lock(mutex_);
  ++stats_.frames_seen;
  ++stats_.frames_processed;
  if (have_sequence_ && frame->sequence > last_sequence_ + 1) {
    stats_.frames_dropped += frame->sequence - last_sequence_ - 1;
  }
  if (processing_ms > budget_ms_) ++stats_.deadline_misses;
  have_sequence_ = true;
  last_sequence_ = frame->sequence;
  stats_.last_sequence = frame->sequence;
  latency_ms_.Add(latency_ms);
  processing_ms_.Add(processing_ms);
}

}  // namespace robotd
