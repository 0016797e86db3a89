#pragma once
// One producer, a few slow consumers: the dashboard's Server-Sent-Event streams. Every subscriber
// has its own bounded queue; publishing never waits for a subscriber. A full queue drops its
// oldest message (counted, and told to the subscriber once it catches up), and a message of a
// coalescing stream ("stats") replaces an older one of the same stream still queued, so a browser
// that reads slowly sees fewer, fresher updates instead of a growing backlog. Thread-safe.
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

namespace robotd {

struct EventFanoutOptions {
  size_t max_subscribers = 4;  // more are refused (the HTTP layer answers 503)
  size_t queue_messages = 64;  // per subscriber; chosen: a few seconds of stats + detections at 15 Hz
  void Check() const;
};

struct FanoutMessage {
  std::string stream;
  std::string data;             // one line of JSON
  uint64_t dropped_before = 0;  // messages this subscriber lost since the previous one it got
};

class EventFanout {
 public:
  class Subscription {
   public:
    ~Subscription();
    Subscription(const Subscription&) = delete;
    Subscription& operator=(const Subscription&) = delete;
    // The next message, waiting at most `timeout`; nullopt on timeout or once the fanout closed.
    std::optional<FanoutMessage> Next(std::chrono::duration<double> timeout);
    bool closed() const;

   private:
    friend class EventFanout;
    explicit Subscription(EventFanout& fanout) : fanout_(fanout) {}
    EventFanout& fanout_;
    std::deque<FanoutMessage> queue_;  // guarded by fanout_.mutex_
    uint64_t dropped_ = 0;             // guarded by fanout_.mutex_: not yet reported
  };

  explicit EventFanout(EventFanoutOptions options);
  ~EventFanout();
  EventFanout(const EventFanout&) = delete;
  EventFanout& operator=(const EventFanout&) = delete;

  // Null when max_subscribers are subscribed or the fanout is closed. The subscription must not
  // outlive the fanout.
  std::unique_ptr<Subscription> Subscribe();
  // Copies the message into every subscriber's queue (nothing when there is none).
  void Publish(const std::string& stream, const std::string& data, bool coalesce);
  // Wakes every waiting subscriber for good; Subscribe returns null from then on.
  void Close();
  size_t subscribers() const;
  uint64_t dropped() const;

 private:
  void Unsubscribe(Subscription* subscription);

  const EventFanoutOptions options_;
  mutable std::mutex mutex_;
  std::condition_variable changed_;
  std::vector<Subscription*> subscriptions_;  // guarded by mutex_
  bool closed_ = false;                       // guarded by mutex_
  uint64_t dropped_ = 0;                      // guarded by mutex_
};

}  // namespace robotd
