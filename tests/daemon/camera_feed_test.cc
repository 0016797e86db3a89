#include "daemon/camera_feed.h"

#include <gtest/gtest.h>

#include <atomic>
#include <thread>

#include "daemon/panorama_task.h"
#include "drivers/fault_injecting_camera.h"
#include "drivers/pattern/pattern_camera.h"
#include "support/wait_until.h"

namespace robotd {
namespace camera_feed_test {

std::shared_ptr<const drivers::Frame> FrameAt(double t_s, uint64_t sequence) {
  auto frame = std::make_shared<drivers::Frame>();
  frame->timestamp = Seconds(t_s);
  frame->sequence = sequence;
  return frame;
}

TEST(FrameMailbox, KeepsOnlyTheNewestFrameAndCountsWhatTheConsumerMissed) {
  FrameMailbox mailbox("test");
  mailbox.Put(FrameAt(1.0, 1));
  mailbox.Put(FrameAt(1.1, 2));
  mailbox.Put(FrameAt(1.2, 3));
  SharedFrame frame = mailbox.TakeNext(std::chrono::milliseconds(10));
  ASSERT_TRUE(frame);
  EXPECT_EQ(frame->sequence, 3u);
  EXPECT_EQ(mailbox.missed(), 2u);
  // Nothing new: the wait times out instead of handing out the same frame again.
  EXPECT_FALSE(mailbox.TakeNext(std::chrono::milliseconds(20)));
  EXPECT_EQ(mailbox.delivered(), 1u);
}

TEST(FrameMailbox, FirstExposedAfterWaitsForALaterExposure) {
  FrameMailbox mailbox("test");
  mailbox.Put(FrameAt(2.0, 1));
  // A frame exposed before T does not qualify, however new it is to this consumer.
  EXPECT_FALSE(mailbox.FirstExposedAfter(Seconds(2.5), std::chrono::milliseconds(20)));
  std::thread producer([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(30));
    mailbox.Put(FrameAt(2.4, 2));
    std::this_thread::sleep_for(std::chrono::milliseconds(30));
    mailbox.Put(FrameAt(2.6, 3));
  });
  SharedFrame frame = mailbox.FirstExposedAfter(Seconds(2.5), std::chrono::seconds(2));
  producer.join();
  ASSERT_TRUE(frame);
  EXPECT_EQ(frame->sequence, 3u);
  // Already in the slot: returned at once.
  EXPECT_TRUE(mailbox.FirstExposedAfter(Seconds(2.5), std::chrono::milliseconds(0)));
}

TEST(FrameMailbox, CloseWakesAWaitingConsumer) {
  FrameMailbox mailbox("test");
  std::thread closer([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(30));
    mailbox.Close();
  });
  const auto start = std::chrono::steady_clock::now();
  EXPECT_FALSE(mailbox.TakeNext(std::chrono::seconds(5)));
  closer.join();
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 1.0);
  mailbox.Put(FrameAt(1, 1));
  EXPECT_FALSE(mailbox.TakeNext(std::chrono::milliseconds(0)));
}

struct FixedHeading final : drivers::Heading {
  FixedHeading() : Heading("fixed") {}
  void Open() override {}
  void Close() override {}
  drivers::DeviceHealth Health() const override { return {true, "", 0, 0}; }
  std::optional<double> YawRad() override { return 0.25; }
};

TEST(CameraFeed, EveryConsumerGetsFramesAndASlowOneOnlyMissesSome) {
  drivers::PatternCameraOptions options;
  options.width_px = 64;
  options.height_px = 48;
  options.rate_hz = 200;
  drivers::PatternCamera camera(options, MakeSteadyClock());
  camera.Open();
  FixedHeading heading;
  CameraFeed feed(CameraFeedOptions{}, camera, nullptr, nullptr, &heading);
  std::shared_ptr<FrameMailbox> fast = feed.AddConsumer("fast");
  std::shared_ptr<FrameMailbox> slow = feed.AddConsumer("slow");
  feed.Start();
  EXPECT_THROW(feed.AddConsumer("late"), std::logic_error);
  int fast_frames = 0, slow_frames = 0;
  uint64_t last_fast = 0;
  const auto until = std::chrono::steady_clock::now() + std::chrono::milliseconds(400);
  std::thread slow_consumer([&] {
    while (std::chrono::steady_clock::now() < until) {
      if (slow->TakeNext(std::chrono::milliseconds(50))) ++slow_frames;
      std::this_thread::sleep_for(std::chrono::milliseconds(40));
    }
  });
  while (std::chrono::steady_clock::now() < until) {
    SharedFrame frame = fast->TakeNext(std::chrono::milliseconds(50));
    if (!frame) continue;
    ++fast_frames;
    EXPECT_GT(frame->sequence, last_fast);
    last_fast = frame->sequence;
    ASSERT_TRUE(frame->heading_at_exposure_rad.has_value());
    EXPECT_DOUBLE_EQ(*frame->heading_at_exposure_rad, 0.25);
    EXPECT_FALSE(frame->odometry_at_exposure.has_value());  // no base
  }
  slow_consumer.join();
  feed.Stop();
  EXPECT_GT(fast_frames, 20);
  EXPECT_GT(slow_frames, 3);
  EXPECT_LT(slow_frames, fast_frames);
  const CameraFeedStats stats = feed.Stats();
  EXPECT_GE(stats.frames, static_cast<uint64_t>(fast_frames));
  ASSERT_EQ(stats.consumers.size(), 2u);
  EXPECT_GT(stats.consumers[1].missed, 0u);
  EXPECT_EQ(stats.camera_errors, 0u);
  EXPECT_LT(feed.heartbeat().SecondsSinceBeat(), 1.0);
}

// A 64x48 pattern camera at 50 Hz behind the fault switch, on real time (the feed's stall
// detection is real time), with a feed that calls 0.2 s without frames a stall.
class CameraFeedFaults : public ::testing::Test {
 protected:
  CameraFeedFaults() {
    drivers::PatternCameraOptions options;
    options.width_px = 64;
    options.height_px = 48;
    options.rate_hz = 50;
    drivers::FaultInjectingCameraOptions faulty;
    faulty.reconnect_period_s = 0.1;
    camera_ = std::make_unique<drivers::FaultInjectingCamera>(
        std::make_unique<drivers::PatternCamera>(options, clock_), faults_, clock_, faulty);
    camera_->Open();
    CameraFeedOptions feed;
    feed.grab_timeout_s = 0.05;
    feed.stall_after_s = 0.2;
    feed_ = std::make_unique<CameraFeed>(feed, *camera_, nullptr, nullptr, nullptr);
    mailbox_ = feed_->AddConsumer("test");
    feed_->Start();
  }
  ~CameraFeedFaults() override { feed_->Stop(); }

  std::string State() const { return feed_->Stats().health.state; }
  bool WaitForState(const std::string& state, double seconds = 3) {
    return test_support::WaitUntil([&] { return State() == state; }, seconds);
  }
  // Takes frames until none comes for `quiet_s` (what was in flight when a fault began).
  void Drain(double quiet_s = 0.1) {
    while (mailbox_->TakeNext(std::chrono::duration<double>(quiet_s))) {
    }
  }

  std::shared_ptr<Clock> clock_ = MakeSteadyClock();
  std::shared_ptr<drivers::CameraFaultSwitch> faults_ = std::make_shared<drivers::CameraFaultSwitch>();
  std::unique_ptr<drivers::FaultInjectingCamera> camera_;
  std::unique_ptr<CameraFeed> feed_;
  std::shared_ptr<FrameMailbox> mailbox_;
};

TEST_F(CameraFeedFaults, WrongSizeFramesAreDroppedCountedAndToldToTheConsumers) {
  ASSERT_TRUE(WaitForState("streaming")) << State();
  EXPECT_TRUE(mailbox_->TakeNext(std::chrono::seconds(1)));
  EXPECT_FALSE(mailbox_->camera_fault().has_value());
  while (feed_->TakeHealthChange()) {
  }
  faults_->Set(drivers::CameraFault::kWrongSize);
  ASSERT_TRUE(WaitForState("wrong_size")) << State();
  EXPECT_TRUE(feed_->TakeHealthChange());
  Drain();
  // Frames keep coming from the camera, but none of them reaches a consumer.
  const uint64_t delivered = feed_->Stats().frames;
  EXPECT_FALSE(mailbox_->TakeNext(std::chrono::milliseconds(200)));
  const CameraFeedStats stats = feed_->Stats();
  EXPECT_EQ(stats.frames, delivered);
  EXPECT_GE(stats.health.wrong_size_frames, 5u);
  EXPECT_NE(stats.health.last_error.find("64x24, the camera negotiated 64x48"), std::string::npos)
      << stats.health.last_error;
  EXPECT_FALSE(stats.health.frames_missing_since.empty());
  EXPECT_GE(stats.health.seconds_since_frame, 0.2);
  const std::optional<CameraFault> fault = mailbox_->camera_fault();
  ASSERT_TRUE(fault.has_value());
  EXPECT_EQ(fault->state, "wrong_size");
  faults_->Set(drivers::CameraFault::kNone);
  ASSERT_TRUE(WaitForState("streaming")) << State();
  SharedFrame frame = mailbox_->TakeNext(std::chrono::seconds(1));
  ASSERT_TRUE(frame);
  EXPECT_EQ(frame->image.rows, 48);
  EXPECT_FALSE(mailbox_->camera_fault().has_value());
  EXPECT_TRUE(feed_->Stats().health.frames_missing_since.empty());
  EXPECT_EQ(feed_->Stats().health.faults, 1u);
}

TEST_F(CameraFeedFaults, ASilentCameraIsStalledAfterTheThresholdAndRecovers) {
  ASSERT_TRUE(WaitForState("streaming")) << State();
  faults_->Set(drivers::CameraFault::kStall);
  const auto stalled_at = std::chrono::steady_clock::now();
  ASSERT_TRUE(WaitForState("stalled")) << State();
  EXPECT_GE(std::chrono::duration<double>(std::chrono::steady_clock::now() - stalled_at).count(), 0.2);
  EXPECT_NE(feed_->Stats().health.last_error.find("no frame for"), std::string::npos);
  ASSERT_TRUE(mailbox_->camera_fault().has_value());
  EXPECT_EQ(mailbox_->camera_fault()->state, "stalled");
  faults_->Set(drivers::CameraFault::kNone);
  ASSERT_TRUE(WaitForState("streaming")) << State();
  EXPECT_FALSE(mailbox_->camera_fault().has_value());
}

TEST_F(CameraFeedFaults, AVanishedCameraIsDisconnectedUntilItReconnects) {
  ASSERT_TRUE(WaitForState("streaming")) << State();
  faults_->Set(drivers::CameraFault::kVanish);
  ASSERT_TRUE(WaitForState("disconnected")) << State();
  Drain();
  // Still gone a while later (the reconnect attempts fail), and said so, not "stalled".
  std::this_thread::sleep_for(std::chrono::milliseconds(400));
  CameraFeedStats stats = feed_->Stats();
  EXPECT_EQ(stats.health.state, "disconnected");
  EXPECT_NE(stats.health.last_error.find("vanish"), std::string::npos) << stats.health.last_error;
  EXPECT_GE(stats.camera_errors, 1u);
  EXPECT_FALSE(mailbox_->TakeNext(std::chrono::milliseconds(0)));
  faults_->Set(drivers::CameraFault::kNone);
  ASSERT_TRUE(WaitForState("streaming")) << State();
  EXPECT_TRUE(mailbox_->TakeNext(std::chrono::seconds(1)));
  EXPECT_EQ(camera_->Health().reconnects, 1u);
}

TEST(RequireCameraFrames, AGoalFailsOnlyOnceTheFaultOutlastedTheGrace) {
  FrameMailbox mailbox("navigator");
  EXPECT_NO_THROW(RequireCameraFrames(mailbox));
  EXPECT_EQ(CameraFaultNote(mailbox), "");
  const auto now = std::chrono::steady_clock::now();
  mailbox.SetCameraFault(CameraFault{"wrong_size", "frame 9 is 64x24, the camera negotiated 64x48: dropped", now});
  EXPECT_NO_THROW(RequireCameraFrames(mailbox, 0.5));  // one bad frame among good ones
  EXPECT_NE(CameraFaultNote(mailbox).find("camera wrong_size: frame 9"), std::string::npos);
  mailbox.SetCameraFault(CameraFault{"disconnected", "sim camera: device gone", now - std::chrono::seconds(2)});
  try {
    RequireCameraFrames(mailbox, 0.5);
    ADD_FAILURE() << "no failure";
  } catch (const GoalFailure& failure) {
    EXPECT_EQ(failure.code(), "device_error");
    EXPECT_NE(std::string(failure.what()).find("the camera is disconnected (for 2 s): sim camera: device gone"),
              std::string::npos)
        << failure.what();
  }
  mailbox.SetCameraFault(std::nullopt);
  EXPECT_NO_THROW(RequireCameraFrames(mailbox));
}

TEST(CameraFeedOptions, StallAfterIsChecked) {
  CameraFeedOptions options;
  options.stall_after_s = 0;
  EXPECT_THROW(options.Check(), std::invalid_argument);
}

}  // namespace camera_feed_test
}  // namespace robotd
