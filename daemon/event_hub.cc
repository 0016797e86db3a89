#include "daemon/event_hub.h"

#include <unistd.h>

namespace robotd {

void EventHub::Publish(std::string stream, protocol::Json data, uint64_t target_client) {
  {
    std::lock_guard lock(mutex_);
    if (queue_.size() >= capacity_) {
      queue_.pop_front();
      dropped_.fetch_add(1);
    }
    queue_.push_back(Event{std::move(stream), std::move(data), target_client});
  }
  const int fd = wake_fd_.load();
  if (fd >= 0) {
    const uint64_t one = 1;
    // An eventfd counter only saturates after 2^64 - 2 writes; a failed write loses nothing but a wake-up.
    [[maybe_unused]] ssize_t n = ::write(fd, &one, sizeof(one));
  }
}

std::vector<Event> EventHub::Drain() {
  std::lock_guard lock(mutex_);
  std::vector<Event> events(std::make_move_iterator(queue_.begin()), std::make_move_iterator(queue_.end()));
  queue_.clear();
  return events;
}

}  // namespace robotd
