#include "daemon/scheduler.h"

#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <thread>

#include "core/clock.h"
#include "core/logging.h"
#include "core/options_check.h"
#include "core/thread_cpu_time.h"

namespace robotd {

namespace scheduler {

using SteadyClock = std::chrono::steady_clock;

double MillisecondsBetween(SteadyClock::time_point from, SteadyClock::time_point to) {
  return std::chrono::duration<double, std::milli>(to - from).count();
}

std::string CostKey(const std::string& method, double scale) {
  char key[64];
  std::snprintf(key, sizeof key, "%s@%.2f", method.c_str(), scale);
  return key;
}

PercentileSummary Summarize(const SlidingPercentiles& samples) {
  return {samples.Percentile(0.5), samples.Percentile(0.95), samples.Percentile(0.99)};
}

}  // namespace scheduler

// The status reply's field names are the structs' own (docs/protocol.md).
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE(PercentileSummary, p50, p95, p99)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE(SelectorStats, active, table, error, describe, decisions, discarded,
                                   chosen, cpu_ms, mean_cpu_ms)

nlohmann::json ToJson(const SchedulerStats& s) {
  return {
      {"frames_seen", s.frames_seen},
      {"frames_processed", s.frames_processed},
      {"frames_downscaled", s.frames_downscaled},
      {"frames_skipped", s.frames_skipped},
      {"skip_reasons", s.skip_reasons},
      {"frames_dropped", s.frames_dropped},
      {"dropped", {{"unseen", s.dropped_unseen}, {"busy", s.dropped_busy}, {"deadline", s.dropped_deadline}}},
      {"probes", s.probes},
      {"deadline_misses", s.deadline_misses},
      {"errors", s.errors},
      {"one_shots", s.one_shots},
      {"camera_errors", s.camera_errors},
      {"methods", s.methods},
      {"latency_ms", s.latency_ms},
      {"processing_ms", s.processing_ms},
      {"stage_ms", s.stage_ms},
      {"cost_estimate_ms", s.cost_estimate_ms},
      {"workers", s.workers},
      {"busy_workers", s.busy_workers},
      {"worker_utilisation", s.worker_utilisation},
      {"budget_ms", s.budget_ms},
      {"last_sequence", s.last_sequence},
      {"selector", s.selector}};
}

void SchedulerOptions::Check() const {
  OptionsCheck("SchedulerOptions")
      .InRange("frame_budget_ms", frame_budget_ms, 0, 10000)
      .InRange("workers", workers, 0, 64)
      .InRange("min_scale", min_scale, 0.1, 1)
      .That(cost_smoothing > 0 && cost_smoothing <= 1, "cost_smoothing",
            "must be in (0, 1], got " + FormatOptionNumber(cost_smoothing))
      .InRange("probe_period_s", probe_period_s, 0.01, 3600)
      .InRange("worker_nice", worker_nice, 0, 19);
}

int DefaultWorkerCount() {
  const int cores = static_cast<int>(std::thread::hardware_concurrency());
  return std::max(1, cores - 1);
}

Scheduler::Scheduler(SchedulerOptions options, const drivers::Camera& camera, FrameMailbox& frames,
                     std::shared_ptr<Clock> clock, MethodPolicy policy, FrameWorkerFactory make_worker,
                     FrameResultSink sink)
    : options_(options),
      camera_(camera),
      frames_(frames),
      clock_(std::move(clock)),
      policy_(std::move(policy)),
      make_worker_(std::move(make_worker)),
      sink_(std::move(sink)) {
  options_.Check();
}

Scheduler::~Scheduler() { Stop(); }

void Scheduler::LoadSelectorBeforeStart() {
  if (options_.selector_table.empty()) return;
  loaded_selector_ =
      std::make_shared<const perception::MethodSelector>(perception::MethodSelector::Read(options_.selector_table));
}

void Scheduler::Start() {
  const drivers::CameraInfo info = camera_.Info();
  const double period_s = info.rate_hz > 0 ? 1.0 / info.rate_hz : 0.1;
  budget_ms_ = options_.frame_budget_ms > 0 ? options_.frame_budget_ms : 2 * period_s * 1000;
  // The mailbox wait is at most this long, so the loop notices a stop request and keeps its
  // heartbeat fresh while no frames come.
  wait_timeout_ = Seconds(std::min(0.25, 2 * period_s));
  have_sequence_ = false;
  std::shared_ptr<const perception::MethodSelector> selector;
  SelectorStats selector_stats;
  selector_stats.table = options_.selector_table.string();
  if (!options_.selector_table.empty()) {
    try {
      if (loaded_selector_ == nullptr) LoadSelectorBeforeStart();
      selector = std::move(loaded_selector_);
      selector_stats.active = true;
      selector_stats.describe = selector->Describe();
      Logger("scheduler")
          ->info("method selector {} ({})", options_.selector_table.string(), selector->Describe());
    } catch (const std::exception& e) {
      selector_stats.error = e.what();
      Logger("scheduler")->warn("method selector not used, the fixed policy runs: {}", e.what());
    }
  }
  const int count = options_.workers > 0 ? options_.workers : DefaultWorkerCount();
  std::vector<std::unique_ptr<Worker>> workers;
  for (int i = 0; i < count; ++i) {
    auto worker = std::make_unique<Worker>();
    worker->impl = make_worker_();
    worker->loop = std::make_unique<LoopThread>("recognition");
    workers.push_back(std::move(worker));
  }
  {
    std::lock_guard lock(mutex_);
    workers_ = std::move(workers);
    stats_.budget_ms = budget_ms_;
    stats_.workers = count;
    stats_.selector = selector_stats;
    selector_ = std::move(selector);
    started_ = std::chrono::steady_clock::now();
    last_probe_ = started_;
  }
  for (auto& worker : workers_) {
    Worker* w = worker.get();
    w->loop->Start([this, w] { WorkerStep(*w); });
  }
  loop_.Start([this] { Step(); });
}

void Scheduler::Stop() {
  loop_.Stop();
  for (auto& worker : workers_) worker->loop->Stop();
  std::vector<PendingShot> orphaned;
  {
    std::lock_guard lock(mutex_);
    orphaned.swap(pending_shots_);
    for (auto& worker : workers_) {
      if (worker->job && worker->job->one_shot) orphaned.push_back({{}, {}, worker->job->one_shot});
      worker->job.reset();
    }
  }
  for (PendingShot& shot : orphaned)
    shot.done(drivers::Frame{}, WorkPlan{}, FrameWorkResult{}, "the daemon is stopping");
}

SchedulerStats Scheduler::Stats() const {
  std::lock_guard lock(mutex_);
  SchedulerStats stats = stats_;
  stats.latency_ms = scheduler::Summarize(latency_ms_);
  stats.processing_ms = scheduler::Summarize(processing_ms_);
  for (const auto& [stage, samples] : stage_ms_) stats.stage_ms[stage] = scheduler::Summarize(samples);
  stats.cost_estimate_ms = cost_ms_;
  stats.selector.cpu_ms = scheduler::Summarize(selector_cpu_ms_);
  if (stats.selector.decisions > 0)
    stats.selector.mean_cpu_ms = selector_total_cpu_ms_ / stats.selector.decisions;
  stats.busy_workers = 0;
  for (const auto& worker : workers_) stats.busy_workers += worker->job ? 1 : 0;
  const double elapsed_ms = scheduler::MillisecondsBetween(started_, std::chrono::steady_clock::now());
  if (elapsed_ms > 0 && stats.workers > 0)
    stats.worker_utilisation = std::min(1.0, busy_ms_ / (elapsed_ms * stats.workers));
  return stats;
}

bool Scheduler::RecognizeOnce(cv::Mat image, std::chrono::duration<double> timeout, OneShotCallback done) {
  constexpr size_t kMaxPendingShots = 4;
  std::lock_guard lock(mutex_);
  if (pending_shots_.size() >= kMaxPendingShots) return false;
  pending_shots_.push_back({std::move(image),
                            std::chrono::steady_clock::now() +
                                std::chrono::duration_cast<std::chrono::steady_clock::duration>(timeout),
                            std::move(done)});
  return true;
}

Scheduler::Worker* Scheduler::IdleWorker() {
  for (auto& worker : workers_)
    if (!worker->job) return worker.get();
  return nullptr;
}

std::vector<double> Scheduler::Scales() const {
  std::vector<double> scales;
  for (double scale : {1.0, 0.75, 0.5, 0.35, 0.25})
    if (scale >= options_.min_scale - 1e-9) scales.push_back(scale);
  return scales;
}

double Scheduler::EstimateMs(const std::string& method, double scale) const {
  if (auto found = cost_ms_.find(scheduler::CostKey(method, scale)); found != cost_ms_.end())
    return found->second;
  // Not measured at this scale: from the nearest measured one, as the pixel count goes (feature
  // extraction, the bulk of the cost, is linear in the pixels).
  double best = 0, best_distance = 1e9;
  for (double other : Scales()) {
    auto found = cost_ms_.find(scheduler::CostKey(method, other));
    if (found == cost_ms_.end() || std::abs(other - scale) >= best_distance) continue;
    best_distance = std::abs(other - scale);
    best = found->second * (scale * scale) / (other * other);
  }
  return best;
}

std::optional<double> Scheduler::FittingScale(const std::string& method, double remaining_ms) const {
  for (double scale : Scales()) {
    if (EstimateMs(method, scale) <= remaining_ms) return scale;
  }
  return std::nullopt;
}

void Scheduler::DispatchOneShots(const SharedFrame& frame) {
  std::vector<PendingShot> expired;
  std::vector<std::pair<PendingShot, std::string>> refused;
  {
    std::lock_guard lock(mutex_);
    const auto now = std::chrono::steady_clock::now();
    for (auto it = pending_shots_.begin(); it != pending_shots_.end();) {
      if (now >= it->expires) {
        expired.push_back(std::move(*it));
        it = pending_shots_.erase(it);
        continue;
      }
      SharedFrame target = frame;
      if (!it->image.empty()) {
        auto file_frame = std::make_shared<drivers::Frame>();
        file_frame->image = it->image;
        file_frame->timestamp = clock_->Now();
        target = file_frame;
      }
      Worker* worker = target ? IdleWorker() : nullptr;
      if (worker == nullptr) {
        ++it;
        continue;
      }
      const MethodChoice choice = policy_(*target, /*one_shot=*/true);
      if (choice.method.empty()) {
        refused.emplace_back(std::move(*it), choice.skip_reason);
        it = pending_shots_.erase(it);
        continue;
      }
      worker->job = Job{target, WorkPlan{choice.method, 1.0}, Seconds(1e18), false, std::move(it->done)};
      worker->loop->Wake();
      it = pending_shots_.erase(it);
    }
  }
  for (PendingShot& shot : expired) {
    shot.done(drivers::Frame{}, WorkPlan{}, FrameWorkResult{}, "no camera frame and idle worker in time");
  }
  for (auto& [shot, reason] : refused) {
    shot.done(drivers::Frame{}, WorkPlan{}, FrameWorkResult{}, "recognition is off: " + reason);
  }
}

void Scheduler::Step() {
  const SharedFrame frame = frames_.TakeNext(wait_timeout_);
  // One-shots first: a request waits for a worker, frames of the stream do not.
  DispatchOneShots(frame);
  if (!frame) return;
  MethodChoice choice = policy_(*frame, /*one_shot=*/false);
  if (selector_ && !choice.method.empty()) ApplySelector(*frame, choice);
  const double age_ms = (clock_->Now() - frame->timestamp).count() * 1000;
  std::lock_guard lock(mutex_);
  ++stats_.frames_seen;
  if (have_sequence_ && frame->sequence > last_sequence_ + 1) {
    const uint64_t unseen = frame->sequence - last_sequence_ - 1;
    stats_.dropped_unseen += unseen;
    stats_.frames_dropped += unseen;
  }
  have_sequence_ = true;
  last_sequence_ = frame->sequence;
  stats_.last_sequence = frame->sequence;
  if (choice.method.empty()) {
    ++stats_.frames_skipped;
    ++stats_.skip_reasons[choice.skip_reason.empty() ? "policy" : choice.skip_reason];
    return;
  }
  Worker* worker = IdleWorker();
  if (worker == nullptr) {
    ++stats_.dropped_busy;
    ++stats_.frames_dropped;
    return;
  }
  const double remaining_ms = budget_ms_ - age_ms;
  std::optional<double> scale = FittingScale(choice.method, remaining_ms);
  bool probe = false;
  const auto now = std::chrono::steady_clock::now();
  const bool probe_due = scheduler::MillisecondsBetween(last_probe_, now) >= options_.probe_period_s * 1000;
  if (!scale) {
    if (!probe_due) {
      ++stats_.dropped_deadline;
      ++stats_.frames_dropped;
      return;
    }
    scale = Scales().back();
    probe = true;
  } else if (probe_due && *scale < 1) {
    // Running reduced: is the next larger scale's estimate stale?
    const std::vector<double> scales = Scales();
    const auto at = std::find(scales.begin(), scales.end(), *scale);
    if (at != scales.begin()) {
      const double larger = *(at - 1);
      const auto measured = measured_at_.find(scheduler::CostKey(choice.method, larger));
      if (measured == measured_at_.end() ||
          scheduler::MillisecondsBetween(measured->second, now) >= options_.probe_period_s * 1000) {
        scale = larger;
        probe = true;
      }
    }
  }
  if (probe) {
    last_probe_ = now;
    ++stats_.probes;
  }
  worker->job =
      Job{frame, WorkPlan{choice.method, *scale}, frame->timestamp + Seconds(budget_ms_ / 1000), probe, {}};
  worker->loop->Wake();
}

void Scheduler::ApplySelector(const drivers::Frame& frame, MethodChoice& choice) {
  const double started = ThreadCpuMs();
  perception::SelectorDecision decision = perception::SelectorDecision::kSift;
  std::string error;
  try {
    decision = selector_->Select(frame.image);
  } catch (const std::exception& e) {  // e.g. a frame too small for the attributes: run it as the policy says
    error = e.what();
  }
  const double cpu_ms = ThreadCpuMs() - started;
  std::lock_guard lock(mutex_);
  selector_cpu_ms_.Add(cpu_ms);
  selector_total_cpu_ms_ += cpu_ms;
  ++stats_.selector.decisions;
  if (!error.empty()) {
    Logger("scheduler")->warn("frame {}: method selector: {}", frame.sequence, error);
    return;
  }
  if (decision == perception::SelectorDecision::kDiscard) {
    ++stats_.selector.discarded;
    choice = {"", "selector"};
    return;
  }
  const std::string method = perception::DecisionName(decision);
  ++stats_.selector.chosen[method];
  // Stage 2 chooses only when the policy has both recognizers' models ("both"); with a single
  // method configured only stage 1 (discard) applies.
  if (choice.method == "both") choice.method = method;
}

void Scheduler::WorkerStep(Worker& worker) {
  if (!worker.niced) {
    worker.niced = true;
    // Linux: a thread's nice value is its own (setpriority on the thread id); raising it needs
    // no privilege. Failing is harmless (recognition only competes on equal terms).
    if (options_.worker_nice > 0)
      (void)::setpriority(PRIO_PROCESS, static_cast<id_t>(::syscall(SYS_gettid)), options_.worker_nice);
  }
  std::optional<Job> job;
  {
    std::lock_guard lock(mutex_);
    if (worker.job) job = *worker.job;
  }
  if (!job) {
    worker.loop->WaitFor(std::chrono::milliseconds(250));
    return;
  }
  const auto started = std::chrono::steady_clock::now();
  FrameWorkResult result;
  std::string error;
  try {
    result = worker.impl->Process(*job->frame, job->plan);
  } catch (const std::exception& e) {
    error = e.what();
  }
  const auto finished = std::chrono::steady_clock::now();
  const double processing_ms = scheduler::MillisecondsBetween(started, finished);
  const Seconds done_at = clock_->Now();
  if (job->one_shot) {
    job->one_shot(*job->frame, job->plan, result, error);
    std::lock_guard lock(mutex_);
    ++stats_.one_shots;
    busy_ms_ += processing_ms;
    worker.job.reset();
    return;
  }
  if (error.empty() && sink_) sink_(*job->frame, job->plan, result);
  std::lock_guard lock(mutex_);
  busy_ms_ += processing_ms;
  worker.job.reset();
  if (!error.empty()) {
    ++stats_.errors;
    Logger("scheduler")->warn("frame {}: {}", job->frame->sequence, error);
    return;
  }
  ++stats_.frames_processed;
  if (job->plan.scale < 1) ++stats_.frames_downscaled;
  ++stats_.methods[job->plan.method];
  if (done_at > job->deadline) ++stats_.deadline_misses;
  latency_ms_.Add((done_at - job->frame->timestamp).count() * 1000);
  processing_ms_.Add(processing_ms);
  for (const perception::StageTime& stage : result.stages) {
    auto [it, added] = stage_ms_.try_emplace(stage.stage, 256);
    it->second.Add(stage.milliseconds);
  }
  const std::string key = scheduler::CostKey(job->plan.method, job->plan.scale);
  auto [cost, added] = cost_ms_.try_emplace(key, processing_ms);
  // A probe's sample replaces the stale average it was run to refresh.
  if (!added)
    cost->second =
        job->probe ? processing_ms : cost->second + options_.cost_smoothing * (processing_ms - cost->second);
  measured_at_[key] = finished;
}

}  // namespace robotd
