// The scheduler with a method-selector table (issue 16): background frames are discarded before
// any worker sees them, the selector picks the method under policy "both", its decisions and cost
// are in the stats, and a missing or corrupt table leaves the fixed policy on with the reason.
#include <gtest/gtest.h>

#include <atomic>
#include <fstream>
#include <map>
#include <mutex>
#include <thread>

#include "core/atomic_file.h"
#include "daemon/daemon_config.h"
#include "daemon/scheduler.h"
#include "drivers/pattern/pattern_camera.h"
#include "perception/method_selection/method_selector.h"
#include "support/temp_dir.h"
#include "support/wait_until.h"

namespace robotd {
namespace scheduler_selector_test {

using perception::FrameLabel;

// Three kinds of frame whose full-image statistics differ: flat (background), uniform noise
// (high entropy: SIFT) and half black, half white (high deviation, one bit of entropy: VT).
enum class Kind { kFlat, kNoise, kHalves };

cv::Mat FrameOf(Kind kind) {
  cv::Mat image(48, 64, CV_8UC1, cv::Scalar(128));
  if (kind == Kind::kNoise) {
    cv::RNG rng(7);
    rng.fill(image, cv::RNG::UNIFORM, 0, 256);
  } else if (kind == Kind::kHalves) {
    image.colRange(0, 32).setTo(0);
    image.colRange(32, 64).setTo(255);
  }
  return image;
}

// A table trained on labelled samples around those three kinds.
void WriteTable(const std::filesystem::path& path) {
  std::vector<perception::SelectorSample> samples;
  for (int i = 0; i < 12; ++i) {
    const double t = i / 11.0;
    perception::SelectorSample background, sift, vt;
    background.label = FrameLabel::kBackground;
    background.attributes.full = {100 + 56 * t, 6 * t, 1.5 * t};
    sift.label = FrameLabel::kSift;
    sift.attributes.full = {110 + 36 * t, 66 + 12 * t, 7.4 + 0.6 * t};
    vt.label = FrameLabel::kVocabularyTree;
    vt.attributes.full = {110 + 36 * t, 115 + 13 * t, 0.8 + 0.6 * t};
    samples.insert(samples.end(), {background, sift, vt});
  }
  perception::MethodSelectorOptions options;
  options.attributes = perception::AttributeSet::kMeanStdEntropy;
  options.image = perception::AttributeImage::kFull;
  options.bins = 8;
  perception::MethodSelector::Train(samples, options).Write(path);
}

// Records the method each frame ran with, by frame sequence.
class RecordingWorker : public FrameWorker {
 public:
  RecordingWorker(std::mutex& mutex, std::map<uint64_t, std::string>& ran) : mutex_(mutex), ran_(ran) {}
  FrameWorkResult Process(const drivers::Frame& frame, const WorkPlan& plan) override {
    std::lock_guard lock(mutex_);
    ran_[frame.sequence] = plan.method;
    return {};
  }

 private:
  std::mutex& mutex_;
  std::map<uint64_t, std::string>& ran_;
};

class SchedulerSelectorTest : public ::testing::Test {
 protected:
  SchedulerSelectorTest() : clock_(MakeSteadyClock()), camera_(drivers::PatternCameraOptions{}, clock_) {}

  // Feeds `rounds` x (flat, noise, halves), each frame once a worker is idle, and stops.
  SchedulerStats Run(const std::filesystem::path& table, int rounds) {
    SchedulerOptions options;
    options.workers = 1;
    options.frame_budget_ms = 5000;  // no deadline drops: only the selector decides
    options.worker_nice = 0;         // a loaded test machine would starve a nicer worker
    options.selector_table = table;
    Scheduler scheduler(
        options, camera_, mailbox_, clock_,
        [](const drivers::Frame&, bool) {
          return MethodChoice{"both", ""};
        },
        [this] { return std::make_unique<RecordingWorker>(mutex_, ran_); }, {});
    scheduler.Start();
    uint64_t fed = 0;
    for (int r = 0; r < rounds; ++r)
      for (Kind kind : {Kind::kFlat, Kind::kNoise, Kind::kHalves}) {
        auto frame = std::make_shared<drivers::Frame>();
        frame->image = FrameOf(kind);
        frame->sequence = ++sequence_;
        frame->timestamp = clock_->Now();
        kinds_[frame->sequence] = kind;
        mailbox_.Put(frame);
        ++fed;
        // The next frame only after this one was seen and its worker is idle again.
        EXPECT_TRUE(test_support::WaitUntil(
            [&] {
              const SchedulerStats s = scheduler.Stats();
              return s.frames_seen == fed && s.busy_workers == 0;
            },
            10));
      }
    scheduler.Stop();
    return scheduler.Stats();
  }

  std::shared_ptr<Clock> clock_;
  drivers::PatternCamera camera_;
  FrameMailbox mailbox_{"scheduler"};
  uint64_t sequence_ = 0;
  std::mutex mutex_;
  std::map<uint64_t, std::string> ran_;
  std::map<uint64_t, Kind> kinds_;
  test_support::TempDir dir_;
};

TEST_F(SchedulerSelectorTest, BackgroundIsDiscardedAndTheSelectorPicksTheMethod) {
  const auto table = dir_.path() / "selector.rsel";
  WriteTable(table);
  const SchedulerStats stats = Run(table, 4);
  EXPECT_TRUE(stats.selector.active) << stats.selector.error;
  EXPECT_EQ(stats.selector.describe, "MSE full, 8 x 8 x 8 cells");
  EXPECT_EQ(stats.frames_seen, 12u);
  EXPECT_EQ(stats.selector.decisions, 12u);
  EXPECT_EQ(stats.selector.discarded, 4u);
  EXPECT_EQ(stats.skip_reasons.at("selector"), 4u);
  EXPECT_EQ(stats.selector.chosen.at("sift"), 4u);
  EXPECT_EQ(stats.selector.chosen.at("vt"), 4u);
  EXPECT_EQ(stats.methods.at("sift"), 4u);
  EXPECT_EQ(stats.methods.at("vt"), 4u);
  for (const auto& [sequence, kind] : kinds_) {
    const auto ran = ran_.find(sequence);
    if (kind == Kind::kFlat) {
      EXPECT_EQ(ran, ran_.end()) << "a background frame reached a worker";
    } else {
      ASSERT_NE(ran, ran_.end());
      EXPECT_EQ(ran->second, kind == Kind::kNoise ? "sift" : "vt");
    }
  }
  EXPECT_GT(stats.selector.mean_cpu_ms, 0);
  EXPECT_LT(stats.selector.cpu_ms.p99, 50);  // a 64 x 48 frame: microseconds
  const nlohmann::json json = ToJson(stats);
  EXPECT_EQ(json["selector"]["discarded"], 4);
  EXPECT_EQ(json["selector"]["chosen"]["vt"], 4);
}

TEST_F(SchedulerSelectorTest, AMissingOrCorruptTableLeavesTheFixedPolicyWithTheReason) {
  const auto missing = dir_.path() / "missing.rsel";
  SchedulerStats stats = Run(missing, 1);
  EXPECT_FALSE(stats.selector.active);
  EXPECT_NE(stats.selector.error.find(missing.string()), std::string::npos) << stats.selector.error;
  EXPECT_EQ(stats.methods.at("both"), 3u);  // every frame ran the configured policy
  EXPECT_EQ(stats.selector.decisions, 0u);

  const auto corrupt = dir_.path() / "corrupt.rsel";
  WriteTable(corrupt);
  const std::string bytes = ReadWholeFile(corrupt);
  WriteFileAtomically(corrupt, bytes.substr(0, bytes.size() / 2));
  stats = Run(corrupt, 1);
  EXPECT_FALSE(stats.selector.active);
  EXPECT_NE(stats.selector.error.find(corrupt.string()), std::string::npos) << stats.selector.error;
  EXPECT_NE(stats.selector.error.find("truncated"), std::string::npos) << stats.selector.error;
  EXPECT_EQ(stats.methods.at("both"), 3u);
}

TEST_F(SchedulerSelectorTest, TheConfigNamesTheTableRelativeToTheDataDirectory) {
  const auto config = dir_.path() / "robotd.toml";
  std::ofstream(config)
      << "[daemon]\ndata_dir = \"/srv/robotd\"\n[recognition]\nselector_table = \"sel.rsel\"\n";
  EXPECT_EQ(CheckConfig(config, {}).scheduler.selector_table, std::filesystem::path("/srv/robotd/sel.rsel"));
  std::ofstream(config) << "[recognition]\nselector_table = \"/abs/sel.rsel\"\n";
  EXPECT_EQ(CheckConfig(config, {}).scheduler.selector_table, std::filesystem::path("/abs/sel.rsel"));
  std::ofstream(config) << "[recognition]\n";
  EXPECT_TRUE(CheckConfig(config, {}).scheduler.selector_table.empty());
}

}  // namespace scheduler_selector_test
}  // namespace robotd
