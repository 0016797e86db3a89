#include "daemon/camera_feed.h"

#include <gtest/gtest.h>

#include <atomic>
#include <thread>

#include "drivers/pattern/pattern_camera.h"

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

}  // namespace camera_feed_test
}  // namespace robotd
