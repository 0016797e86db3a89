#pragma once
// A loop's proof of progress: the loop beats once per iteration; the watchdog and `status` read
// how long ago that was. A loop that hangs stops beating, and systemd's watchdog then fires.
#include <atomic>
#include <chrono>
#include <string>

namespace robotd {

class Heartbeat {
 public:
  explicit Heartbeat(std::string name) : name_(std::move(name)) {}
  void Beat() { last_ns_.store(NowNs(), std::memory_order_relaxed); }
  void SetRunning(bool running) {
    running_.store(running);
    if (running) Beat();
  }
  bool running() const { return running_.load(); }
  // Seconds since the last beat; large when never beaten.
  double SecondsSinceBeat() const {
    const int64_t last = last_ns_.load(std::memory_order_relaxed);
    return last == 0 ? 1e9 : static_cast<double>(NowNs() - last) * 1e-9;
  }
  const std::string& name() const { return name_; }

 private:
  static int64_t NowNs() {
    return std::chrono::duration_cast<std::chrono::nanoseconds>(
               std::chrono::steady_clock::now().time_since_epoch())
        .count();
  }
  std::string name_;
  std::atomic<int64_t> last_ns_{0};
  std::atomic<bool> running_{false};
};

}  // namespace robotd
