#pragma once
// Waiting in real time for something another thread (or process) does.
#include <chrono>
#include <functional>
#include <thread>

namespace robotd::test_support {

// Polls `condition` every `poll` until it holds or `timeout_s` passed; the last poll decides.
inline bool WaitUntil(const std::function<bool()>& condition, double timeout_s,
                      std::chrono::milliseconds poll = std::chrono::milliseconds(5)) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (std::chrono::steady_clock::now() < deadline) {
    if (condition()) return true;
    std::this_thread::sleep_for(poll);
  }
  return condition();
}

// Seconds of real time since `start`.
inline double SecondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

// Seconds of real time `action` took (a Close that must interrupt a device's attempt, ...).
inline double SecondsToRun(const std::function<void()>& action) {
  const auto start = std::chrono::steady_clock::now();
  action();
  return SecondsSince(start);
}

}  // namespace robotd::test_support
