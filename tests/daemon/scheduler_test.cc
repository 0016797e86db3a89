// The recognition scheduler (issue 15) with deliberately slow fake workers: frames that cannot
// meet their deadline are downscaled or skipped (never queued), misses are counted, the policy's
// skip reasons are counted, and one-shot requests run on the next frame or on a given image.
#include "daemon/scheduler.h"

#include <gtest/gtest.h>

#include <atomic>
#include <thread>

#include "drivers/pattern/pattern_camera.h"
#include "support/wait_until.h"

namespace robotd {
namespace scheduler_test {

using std::chrono::milliseconds;

// Sleeps `full_ms` x scale^exponent per frame, counts what it ran and how many ran at once.
class SlowWorker : public FrameWorker {
 public:
  SlowWorker(double full_ms, double exponent, std::atomic<int>& running, std::atomic<int>& most_running)
      : full_ms_(full_ms), exponent_(exponent), running_(running), most_running_(most_running) {}
  FrameWorkResult Process(const drivers::Frame& frame, const WorkPlan& plan) override {
    const int now = ++running_;
    int most = most_running_.load();
    while (now > most && !most_running_.compare_exchange_weak(most, now)) {
    }
    std::this_thread::sleep_for(
        std::chrono::duration<double, std::milli>(full_ms_ * std::pow(plan.scale, exponent_)));
    --running_;
    FrameWorkResult result;
    perception::Detection detection;
    detection.object = "thing";
    detection.frame_sequence = frame.sequence;
    result.detections.push_back(detection);
    result.stages.push_back({plan.method + ".features", full_ms_});
    return result;
  }

 private:
  double full_ms_, exponent_;
  std::atomic<int>& running_;
  std::atomic<int>& most_running_;
};

class SchedulerTest : public ::testing::Test {
 protected:
  SchedulerTest() : clock_(MakeSteadyClock()), camera_(CameraOptions(), clock_) {}

  static drivers::PatternCameraOptions CameraOptions() {
    drivers::PatternCameraOptions options;
    options.rate_hz = 30;
    return options;
  }

  std::unique_ptr<Scheduler> Make(SchedulerOptions options, double full_ms, double exponent,
                                  MethodPolicy policy = {}) {
    if (!policy) policy = [](const drivers::Frame&, bool) { return MethodChoice{"sift", ""}; };
    return std::make_unique<Scheduler>(
        options, camera_, mailbox_, clock_, policy,
        [this, full_ms, exponent] {
          return std::make_unique<SlowWorker>(full_ms, exponent, running_, most_running_);
        },
        [this](const drivers::Frame&, const WorkPlan&, const FrameWorkResult& result) {
          published_ += static_cast<int>(result.detections.size());
        });
  }

  // A scheduler of `workers` fake workers fed `frames` frames at 30 Hz, stopped, its stats.
  SchedulerStats RunFor(int workers, double full_ms, double exponent, int frames,
                        double probe_period_s = 1.0) {
    SchedulerOptions options;
    options.workers = workers;
    options.probe_period_s = probe_period_s;
    auto scheduler = Make(options, full_ms, exponent);
    scheduler->Start();
    Feed(frames);
    scheduler->Stop();
    return scheduler->Stats();
  }

  // Puts `count` frames into the mailbox at 30 Hz, each exposed "now".
  void Feed(int count) {
    auto image = cv::Mat(48, 64, CV_8UC1, cv::Scalar(128));
    for (int i = 0; i < count; ++i) {
      auto frame = std::make_shared<drivers::Frame>();
      frame->image = image;
      frame->sequence = ++sequence_;
      frame->timestamp = clock_->Now();
      mailbox_.Put(frame);
      std::this_thread::sleep_for(milliseconds(33));
    }
  }

  std::shared_ptr<Clock> clock_;
  drivers::PatternCamera camera_;
  FrameMailbox mailbox_{"scheduler"};
  uint64_t sequence_ = 0;
  std::atomic<int> running_{0}, most_running_{0}, published_{0};
};

TEST_F(SchedulerTest, WorkThatCannotMeetItsDeadlineIsSkippedNotQueuedAndMissesAreCounted) {
  // 150 ms per frame at any scale against a 66.7 ms budget (two periods at 30 Hz), for 2 s.
  const SchedulerStats stats = RunFor(1, 150, 0, 60, 0.5);
  EXPECT_NEAR(stats.budget_ms, 66.67, 0.1);
  EXPECT_GE(stats.frames_seen, 50u);
  // Learning at full size and at the smallest scale, then a probe per 0.5 s: nowhere near 60.
  EXPECT_GE(stats.frames_processed, 2u);
  EXPECT_LE(stats.frames_processed, 10u);
  EXPECT_GT(stats.dropped_deadline, 20u) << "the estimate should skip most frames";
  EXPECT_GE(stats.probes, 1u);
  EXPECT_EQ(stats.deadline_misses, stats.frames_processed);  // every one it ran was late
  // Nothing waited for a worker: a frame is either run at once or accounted as not run.
  EXPECT_EQ(stats.frames_seen, stats.frames_processed + stats.errors + stats.dropped_busy +
                                   stats.dropped_deadline + stats.frames_skipped);
  EXPECT_EQ(most_running_.load(), 1);
  // Latency stays one run plus a little: no queue in front of the worker.
  EXPECT_LT(stats.latency_ms.p99, 150 + 120);
  EXPECT_EQ(published_.load(), static_cast<int>(stats.frames_processed));
  EXPECT_GT(stats.cost_estimate_ms.at("sift@1.00"), 100);
}

TEST_F(SchedulerTest, DownscalesWhenOnlyASmallerFrameFitsTheBudget) {
  // 80 ms at full size, 45 ms at 0.75 (cost ~ pixels): full size misses 66.7 ms, 0.75 fits.
  const SchedulerStats stats = RunFor(1, 80, 2, 45);
  EXPECT_GE(stats.frames_downscaled, 8u);
  EXPECT_GE(stats.frames_processed, stats.frames_downscaled);
  // Only the first frame (learning the full-size cost), a probe of the full size after a second
  // and a frame delayed by a busy machine may miss.
  EXPECT_LE(stats.deadline_misses, 4u);
  EXPECT_LT(stats.deadline_misses, stats.frames_processed / 3);
  EXPECT_GT(stats.worker_utilisation, 0.3);
  EXPECT_EQ(stats.methods.at("sift"), stats.frames_processed);
}

TEST_F(SchedulerTest, APoolRunsFramesSideBySideAndDropsWhatFindsNoIdleWorker) {
  // 50 ms per frame at 30 Hz: one worker could take every other frame, two take nearly all.
  const SchedulerStats stats = RunFor(2, 50, 0, 45);
  EXPECT_EQ(stats.workers, 2);
  EXPECT_EQ(most_running_.load(), 2);
  EXPECT_GE(stats.frames_processed, stats.frames_seen * 2 / 3);
  EXPECT_EQ(stats.frames_seen, stats.frames_processed + stats.errors + stats.dropped_busy +
                                   stats.dropped_deadline + stats.frames_skipped);
  ASSERT_TRUE(stats.stage_ms.contains("sift.features"));
  EXPECT_DOUBLE_EQ(stats.stage_ms.at("sift.features").p99, 50);
}

TEST_F(SchedulerTest, PolicySkipsAreCountedAndAOneShotRunsAnyway) {
  SchedulerOptions options;
  options.workers = 1;
  auto scheduler = Make(options, 5, 0, [](const drivers::Frame&, bool one_shot) {
    return one_shot ? MethodChoice{"vt", ""} : MethodChoice{"", "navigation"};
  });
  scheduler->Start();
  std::atomic<int> answers{0};
  std::string method, error;
  uint64_t answered_sequence = 0;
  std::mutex answer_mutex;
  auto done = [&](const drivers::Frame& frame, const WorkPlan& plan, const FrameWorkResult& result,
                  const std::string& e) {
    std::lock_guard lock(answer_mutex);
    method = plan.method;
    error = e;
    answered_sequence = frame.sequence;
    EXPECT_EQ(result.detections.size(), e.empty() ? 1u : 0u);
    ++answers;
  };
  ASSERT_TRUE(scheduler->RecognizeOnce(cv::Mat(), std::chrono::seconds(5), done));
  Feed(10);
  ASSERT_TRUE(test_support::WaitUntil([&] { return answers.load() == 1; }, 5));
  {
    std::lock_guard lock(answer_mutex);
    EXPECT_EQ(method, "vt");
    EXPECT_EQ(error, "");
    EXPECT_GE(answered_sequence, 1u);
  }
  // An image of the client's runs without any camera frame.
  ASSERT_TRUE(
      scheduler->RecognizeOnce(cv::Mat(32, 32, CV_8UC1, cv::Scalar(9)), std::chrono::seconds(5), done));
  ASSERT_TRUE(test_support::WaitUntil([&] { return answers.load() == 2; }, 5));
  {
    std::lock_guard lock(answer_mutex);
    EXPECT_EQ(answered_sequence, 0u);
  }
  scheduler->Stop();
  const SchedulerStats stats = scheduler->Stats();
  EXPECT_EQ(stats.frames_processed, 0u);
  EXPECT_EQ(stats.frames_skipped, stats.frames_seen);
  EXPECT_EQ(stats.skip_reasons.at("navigation"), stats.frames_seen);
  EXPECT_EQ(stats.one_shots, 2u);
  EXPECT_EQ(published_.load(), 0);  // one-shots answer their caller, not the stream
}

TEST_F(SchedulerTest, AOneShotWithoutFramesTimesOutWithAnError) {
  auto scheduler = Make(SchedulerOptions{}, 5, 0);
  scheduler->Start();
  std::atomic<bool> failed{false};
  ASSERT_TRUE(scheduler->RecognizeOnce(cv::Mat(), milliseconds(100),
                                       [&](const drivers::Frame&, const WorkPlan&, const FrameWorkResult&,
                                           const std::string& error) { failed = !error.empty(); }));
  EXPECT_TRUE(test_support::WaitUntil([&] { return failed.load(); }, 3));
  scheduler->Stop();
}

TEST(SchedulerOptions, ChecksEveryField) {
  SchedulerOptions options;
  options.workers = -1;
  EXPECT_THROW(options.Check(), std::invalid_argument);
  options = {};
  options.min_scale = 0;
  EXPECT_THROW(options.Check(), std::invalid_argument);
  options = {};
  options.cost_smoothing = 0;
  EXPECT_THROW(options.Check(), std::invalid_argument);
  EXPECT_GE(DefaultWorkerCount(), 1);
}

}  // namespace scheduler_test
}  // namespace robotd
