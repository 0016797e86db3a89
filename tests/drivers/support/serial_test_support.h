#pragma once
// Small helpers shared by the serial driver tests (PTU-46, P2OS).
#include <chrono>
#include <filesystem>
#include <functional>
#include <string>
#include <thread>

#include <unistd.h>

#include <gtest/gtest.h>

namespace robotd::drivers::testing {

// A fresh path in the test's temporary folder for a simulator's pty link.
inline std::string UniqueLinkPath(const std::string& stem) {
  static int counter = 0;
  return (std::filesystem::path(::testing::TempDir()) /
          (stem + "_" + std::to_string(::getpid()) + "_" + std::to_string(++counter)))
      .string();
}

// Polls `condition` every 5 ms until it holds or `timeout_s` passed.
inline bool WaitUntil(const std::function<bool()>& condition, double timeout_s) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (std::chrono::steady_clock::now() < deadline) {
    if (condition()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return condition();
}

}  // namespace robotd::drivers::testing
