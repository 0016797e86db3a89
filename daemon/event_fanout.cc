#include "daemon/event_fanout.h"

#include <algorithm>

#include "core/options_check.h"

namespace robotd {

void EventFanoutOptions::Check() const {
  OptionsCheck("EventFanoutOptions")
      .InRange("max_subscribers", static_cast<double>(max_subscribers), 1, 256)
      .InRange("queue_messages", static_cast<double>(queue_messages), 2, 1 << 16);
}

EventFanout::EventFanout(EventFanoutOptions options) : options_(options) { options_.Check(); }

EventFanout::~EventFanout() { Close(); }

std::unique_ptr<EventFanout::Subscription> EventFanout::Subscribe() {
  std::lock_guard lock(mutex_);
  if (closed_ || subscriptions_.size() >= options_.max_subscribers) return nullptr;
  std::unique_ptr<Subscription> subscription(new Subscription(*this));
  subscriptions_.push_back(subscription.get());
  return subscription;
}

void EventFanout::Unsubscribe(Subscription* subscription) {
  std::lock_guard lock(mutex_);
  std::erase(subscriptions_, subscription);
}

void EventFanout::Publish(const std::string& stream, const std::string& data, bool coalesce) {
  {
    std::lock_guard lock(mutex_);
    if (closed_ || subscriptions_.empty()) return;
    for (Subscription* subscription : subscriptions_) {
      std::deque<FanoutMessage>& queue = subscription->queue_;
      if (coalesce) {
        auto same = std::find_if(queue.begin(), queue.end(),
                                 [&](const FanoutMessage& queued) { return queued.stream == stream; });
        if (same != queue.end()) {
          same->data = data;  // the fresher value, at the older one's place in the order
          continue;
        }
      }
      if (queue.size() >= options_.queue_messages) {
        queue.pop_front();
        ++subscription->dropped_;
        ++dropped_;
      }
      queue.push_back(FanoutMessage{stream, data, 0});
    }
  }
  changed_.notify_all();
}

void EventFanout::Close() {
  {
    std::lock_guard lock(mutex_);
    closed_ = true;
  }
  changed_.notify_all();
}

size_t EventFanout::subscribers() const {
  std::lock_guard lock(mutex_);
  return subscriptions_.size();
}

uint64_t EventFanout::dropped() const {
  std::lock_guard lock(mutex_);
  return dropped_;
}

EventFanout::Subscription::~Subscription() { fanout_.Unsubscribe(this); }

std::optional<FanoutMessage> EventFanout::Subscription::Next(std::chrono::duration<double> timeout) {
  std::unique_lock lock(fanout_.mutex_);
  fanout_.changed_.wait_for(lock, timeout, [this] { return fanout_.closed_ || !queue_.empty(); });
  if (fanout_.closed_ || queue_.empty()) return std::nullopt;
  FanoutMessage message = std::move(queue_.front());
  queue_.pop_front();
  message.dropped_before = dropped_;
  dropped_ = 0;
  return message;
}

bool EventFanout::Subscription::closed() const {
  std::lock_guard lock(fanout_.mutex_);
  return fanout_.closed_;
}

}  // namespace robotd
