#pragma once
// The end-to-end tests' daemon: the real robotd binary started on a configuration in a fresh
// folder (socket, data and log there too), and the real robotctl talking to it.
#include <gtest/gtest.h>

#include <chrono>
#include <csignal>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <sstream>
#include <memory>
#include <string>
#include <vector>

#include "support/process.h"
#include "tests/integration/support/robotd_binaries.h"
#include "support/temp_dir.h"

namespace robotd::test_support {

class DaemonTest : public ::testing::Test {
 protected:
  DaemonTest() : socket_((dir_ / "robotd.sock").string()), config_(dir_ / "robotd.toml") {}

  // Starts robotd on config_ and waits (up to `wait_s`) until its socket answers.
  void StartDaemon(double wait_s = 30) {
    daemon_ = std::make_unique<BackgroundProcess>(
        std::vector<std::string>{kRobotd, "--config", config_.string(), "--socket", socket_, "--data-dir",
                                 (dir_ / "data").string(), "--log-target", "stderr"},
        dir_ / "robotd.log");
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(wait_s);
    while (std::chrono::steady_clock::now() < deadline) {
      if (Ctl({"status"}).exit_code == 0) return;
      ASSERT_FALSE(daemon_->Wait(std::chrono::milliseconds(10)).has_value()) << Log();
    }
    FAIL() << "robotd did not come up: " << Log();
  }

  // SIGTERM; the daemon must exit within 10 s.
  void StopDaemon() {
    if (!daemon_) return;
    daemon_->Signal(SIGTERM);
    EXPECT_TRUE(daemon_->Wait(std::chrono::seconds(10)).has_value());
    daemon_.reset();
  }

  // The data of the last "nav" event a `robotctl --json` goal command printed.
  static nlohmann::json LastEvent(const std::string& out) {
    nlohmann::json last;
    std::istringstream lines(out);
    for (std::string line; std::getline(lines, line);) {
      nlohmann::json message = nlohmann::json::parse(line, nullptr, false);
      if (!message.is_discarded() && message.value("event", "") == "nav") last = message["data"];
    }
    return last;
  }

  // robotctl with these arguments, on this daemon's socket.
  CommandResult Ctl(std::vector<std::string> args) {
    args.insert(args.begin(), {kRobotctl, "--socket", socket_});
    return RunCommand(args, dir_.path());
  }

  std::string Log() { return ReadFileText(dir_ / "robotd.log"); }

  TempDir dir_;
  std::string socket_;
  std::filesystem::path config_;
  std::unique_ptr<BackgroundProcess> daemon_;
};

}  // namespace robotd::test_support
