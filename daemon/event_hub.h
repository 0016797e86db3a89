#pragma once
// Events from any thread (stats, navigation progress, detections) to the server thread, which
// sends them to subscribed clients. Bounded: when the server falls behind, the oldest events are
// dropped and counted, never queued without limit.
#include <atomic>
#include <cstdint>
#include <deque>
#include <mutex>
#include <string>
#include <vector>

#include "daemon/protocol.h"

namespace robotd {

struct Event {
  std::string stream;      // "stats", "nav", "detections", ...
  protocol::Json data;
  uint64_t target_client;  // 0: every subscriber of the stream; else also this client, subscribed or not
};

class EventHub {
 public:
  explicit EventHub(size_t capacity = 4096) : capacity_(capacity) {}
  void Publish(std::string stream, protocol::Json data, uint64_t target_client = 0);
  std::vector<Event> Drain();
  // An eventfd the hub writes to on every publish, so a poll() loop wakes up; -1 for none.
  void SetWakeFd(int fd) { wake_fd_.store(fd); }
  uint64_t dropped() const { return dropped_.load(); }

 private:
  size_t capacity_;
  std::mutex mutex_;
  std::deque<Event> queue_;
  std::atomic<int> wake_fd_{-1};
  std::atomic<uint64_t> dropped_{0};
};

}  // namespace robotd
