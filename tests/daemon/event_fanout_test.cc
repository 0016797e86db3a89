#include "daemon/event_fanout.h"

#include <gtest/gtest.h>

#include <thread>
#include <vector>

namespace robotd {
namespace event_fanout_test {

using namespace std::chrono_literals;

// Every message queued for `subscription`, without waiting.
std::vector<FanoutMessage> Drain(EventFanout::Subscription& subscription) {
  std::vector<FanoutMessage> messages;
  while (auto message = subscription.Next(0s)) messages.push_back(*message);
  return messages;
}

TEST(EventFanout, EverySubscriberGetsEveryMessageInOrder) {
  EventFanout fanout(EventFanoutOptions{});
  auto a = fanout.Subscribe();
  auto b = fanout.Subscribe();
  fanout.Publish("nav", "1", false);
  fanout.Publish("detections", "2", false);
  for (auto* subscription : {a.get(), b.get()}) {
    const auto queued = Drain(*subscription);
    ASSERT_EQ(queued.size(), 2u);
    EXPECT_EQ(queued[0].stream, "nav");
    EXPECT_EQ(queued[0].data, "1");
    EXPECT_EQ(queued[1].data, "2");
  }
}

TEST(EventFanout, AFullQueueDropsTheOldestAndSaysHowManyWereMissed) {
  EventFanout fanout(EventFanoutOptions{4, 3});
  auto slow = fanout.Subscribe();
  for (int i = 0; i < 10; ++i) fanout.Publish("nav", std::to_string(i), false);
  auto first = slow->Next(0s);
  ASSERT_TRUE(first);
  EXPECT_EQ(first->data, "7");  // 0..6 were dropped
  EXPECT_EQ(first->dropped_before, 7u);
  EXPECT_EQ(slow->Next(0s)->dropped_before, 0u);
  EXPECT_EQ(fanout.dropped(), 7u);
}

TEST(EventFanout, ACoalescingStreamKeepsOnlyTheFreshestQueuedValue) {
  EventFanout fanout(EventFanoutOptions{4, 8});
  auto subscription = fanout.Subscribe();
  fanout.Publish("stats", "old", true);
  fanout.Publish("nav", "goal", false);
  fanout.Publish("stats", "new", true);
  const auto queued = Drain(*subscription);
  ASSERT_EQ(queued.size(), 2u);
  EXPECT_EQ(queued[0].stream, "stats");
  EXPECT_EQ(queued[0].data, "new");
  EXPECT_EQ(queued[1].data, "goal");
  EXPECT_EQ(fanout.dropped(), 0u);
}

TEST(EventFanout, RefusesSubscribersBeyondTheLimitAndFreesTheSlotOnDestruction) {
  EventFanout fanout(EventFanoutOptions{2, 8});
  auto a = fanout.Subscribe();
  auto b = fanout.Subscribe();
  EXPECT_EQ(fanout.Subscribe(), nullptr);
  a.reset();
  EXPECT_NE(fanout.Subscribe(), nullptr);
}

TEST(EventFanout, CloseWakesAWaitingSubscriberAtOnce) {
  EventFanout fanout(EventFanoutOptions{});
  auto subscription = fanout.Subscribe();
  const auto start = std::chrono::steady_clock::now();
  std::thread closer([&] {
    std::this_thread::sleep_for(50ms);
    fanout.Close();
  });
  EXPECT_FALSE(subscription->Next(10s));
  closer.join();
  EXPECT_LT(std::chrono::steady_clock::now() - start, 2s);
  EXPECT_TRUE(subscription->closed());
  EXPECT_EQ(fanout.Subscribe(), nullptr);
}

TEST(EventFanout, PublishingWithoutSubscribersQueuesNothing) {
  EventFanout fanout(EventFanoutOptions{});
  for (int i = 0; i < 100; ++i) fanout.Publish("nav", "x", false);
  auto late = fanout.Subscribe();
  EXPECT_FALSE(late->Next(0s));
}

TEST(EventFanout, OptionsCheckNamesTheField) {
  EXPECT_THROW(EventFanout(EventFanoutOptions{0, 8}), std::invalid_argument);
  try {
    EventFanoutOptions{4, 1}.Check();
    FAIL();
  } catch (const std::invalid_argument& error) {
    EXPECT_NE(std::string(error.what()).find("queue_messages"), std::string::npos);
  }
}

}  // namespace event_fanout_test
}  // namespace robotd
