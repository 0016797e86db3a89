// The real robotd binary driven by the real robotctl binary, as a user would.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <fstream>
#include <future>
#include <nlohmann/json.hpp>

#include "tests/integration/support/daemon_under_test.h"

namespace robotd {
namespace daemon_end_to_end_test {

using nlohmann::json;
using std::chrono::milliseconds;

using test_support::kRobotctl;
using test_support::kRobotd;

class EndToEnd : public test_support::DaemonTest {
 protected:
  void SetUp() override { WriteConfig("info", true); }

  void WriteConfig(const std::string& log_level, bool allow_shutdown, const std::string& extra = "") {
    std::ofstream(config_)
        << "[daemon]\nlog_level = \"" << log_level
        << "\"\nallow_shutdown = " << (allow_shutdown ? "true" : "false")
        << "\n[scheduler]\nstats_period_s = 0.2\n"
        << "[camera]\ndriver = \"pattern\"\nrate_hz = 30\nwidth_px = 320\nheight_px = 240\n"
        << extra;
  }
};

TEST_F(EndToEnd, StatusInTextAndJson) {
  StartDaemon();
  auto text = Ctl({"status"});
  EXPECT_EQ(text.exit_code, 0);
  EXPECT_NE(text.out.find("robotd 0.1.0"), std::string::npos) << text.out;
  EXPECT_NE(text.out.find("camera     pattern: connected, 320x240"), std::string::npos) << text.out;
  auto machine = Ctl({"--json", "status"});
  ASSERT_EQ(machine.exit_code, 0);
  json reply = json::parse(machine.out);
  EXPECT_TRUE(reply["ok"].get<bool>());
  EXPECT_EQ(reply["result"]["config"], std::filesystem::absolute(config_).string());
  EXPECT_EQ(reply["result"]["socket"], socket_);
  EXPECT_TRUE(reply["result"]["healthy"].get<bool>());
  for (const char* thread : {"server", "scheduler", "navigator"}) {
    EXPECT_TRUE(reply["result"]["threads"][thread]["running"].get<bool>()) << thread;
  }
  struct stat st {};
  ASSERT_EQ(::stat(socket_.c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0660u);
}

TEST_F(EndToEnd, FramesFlowThroughTheScheduler) {
  StartDaemon();
  auto watch = Ctl({"--json", "watch", "stats", "--count", "3", "--duration", "10"});
  ASSERT_EQ(watch.exit_code, 0) << watch.err;
  std::istringstream lines(watch.out);
  std::string line, last;
  int events = 0;
  while (std::getline(lines, line)) {
    json message = json::parse(line);
    if (message.contains("event")) {
      ++events;
      last = line;
    }
  }
  EXPECT_EQ(events, 3);
  // The pattern camera has no world to build models from and the data folder none: the frames
  // reach the scheduler, which skips them until models are loaded (issue 15).
  const json scheduler = json::parse(last)["data"]["scheduler"];
  EXPECT_GT(scheduler["frames_seen"].get<int>(), 0);
  EXPECT_EQ(scheduler["skip_reasons"].value("no_models", 0), scheduler["frames_skipped"].get<int>()) << scheduler.dump();
}

TEST_F(EndToEnd, BadRequestsAreRefusedAndDaemonKeepsServing) {
  StartDaemon();
  auto unknown = Ctl({"call", "fly"});
  EXPECT_EQ(unknown.exit_code, 1);
  EXPECT_NE(unknown.err.find("unknown_command"), std::string::npos) << unknown.err;
  auto wrong_type = Ctl({"call", "goto", "{\"node\": 5}"});
  EXPECT_EQ(wrong_type.exit_code, 1);
  EXPECT_NE(wrong_type.err.find("invalid_args"), std::string::npos) << wrong_type.err;
  auto bad_json = Ctl({"call", "goto", "{node"});
  EXPECT_EQ(bad_json.exit_code, 2);
  EXPECT_EQ(Ctl({"status"}).exit_code, 0);
}

TEST_F(EndToEnd, TwentyConcurrentClients) {
  StartDaemon();
  std::vector<std::future<test_support::CommandResult>> results;
  for (int i = 0; i < 20; ++i) {
    results.push_back(std::async(std::launch::async, [this] { return Ctl({"--json", "status"}); }));
  }
  int ok = 0;
  for (auto& result : results) {
    test_support::CommandResult r = result.get();
    if (r.exit_code == 0 && json::parse(r.out)["ok"].get<bool>()) ++ok;
  }
  EXPECT_EQ(ok, 20);
}

TEST_F(EndToEnd, GotoWithoutMapFailsClearly) {
  StartDaemon();
  auto go = Ctl({"goto", "kitchen", "--wait", "--wait-timeout", "10"});
  EXPECT_EQ(go.exit_code, 1);
  EXPECT_NE(go.out.find("accepted"), std::string::npos) << go.out;
  EXPECT_NE(go.out.find("failed: no_map"), std::string::npos) << go.out;
  auto cancel = Ctl({"cancel", "1"});
  EXPECT_EQ(cancel.exit_code, 1);
  EXPECT_NE(cancel.err.find("not_found"), std::string::npos) << cancel.err;
}

TEST_F(EndToEnd, SigtermShutsDownWithinOneSecond) {
  StartDaemon();
  const auto start = std::chrono::steady_clock::now();
  daemon_->Signal(SIGTERM);
  auto status = daemon_->Wait(milliseconds(5000));
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  ASSERT_TRUE(status.has_value());
  EXPECT_EQ(*status, 0);
  EXPECT_LT(seconds, 1.0);
  RecordProperty("shutdown_ms", static_cast<int>(seconds * 1000));
  std::cout << "SIGTERM to exit: " << seconds * 1000 << " ms\n";
  EXPECT_FALSE(std::filesystem::exists(socket_));  // socket removed
  EXPECT_NE(Log().find("shutdown took"), std::string::npos);
}

TEST_F(EndToEnd, ShutdownCommandHonoursConfig) {
  WriteConfig("info", false);
  StartDaemon();
  auto refused = Ctl({"shutdown"});
  EXPECT_EQ(refused.exit_code, 1);
  EXPECT_NE(refused.err.find("not_allowed"), std::string::npos);
  daemon_->Signal(SIGTERM);
  ASSERT_TRUE(daemon_->Wait(milliseconds(5000)).has_value());
  WriteConfig("info", true);
  StartDaemon();
  EXPECT_EQ(Ctl({"shutdown"}).exit_code, 0);
  auto status = daemon_->Wait(milliseconds(5000));
  ASSERT_TRUE(status.has_value());
  EXPECT_EQ(*status, 0);
}

TEST_F(EndToEnd, SighupReloadsLogLevelAndNamesRestartKeys) {
  StartDaemon();
  WriteConfig("debug", true);
  std::ofstream(config_, std::ios::app) << "[daemon.unused]\n";  // makes the file invalid
  daemon_->Signal(SIGHUP);
  for (int i = 0; i < 200 && Log().find("reload failed") == std::string::npos; ++i) {
    std::this_thread::sleep_for(milliseconds(10));
  }
  EXPECT_NE(Log().find("reload failed, keeping the running configuration"), std::string::npos) << Log();
  EXPECT_EQ(json::parse(Ctl({"--json", "status"}).out)["result"]["log_level"], "info");

  {
    // Change a key that needs a restart as well as the live one.
    std::ofstream out(config_);
    out << "[daemon]\nlog_level = \"debug\"\n[scheduler]\nstats_period_s = 0.5\n"
        << "[camera]\ndriver = \"pattern\"\nrate_hz = 30\nwidth_px = 320\nheight_px = 240\n";
  }
  daemon_->Signal(SIGHUP);
  // The restart keys are logged after the new level: wait for both (a TSan run read the log
  // between the two lines).
  for (int i = 0; i < 500 && Log().find("take effect after a restart") == std::string::npos; ++i) {
    std::this_thread::sleep_for(milliseconds(10));
  }
  EXPECT_NE(Log().find("log level is now debug"), std::string::npos) << Log();
  EXPECT_NE(Log().find("scheduler.stats_period_s changed; these take effect after a restart"),
            std::string::npos)
      << Log();
  EXPECT_EQ(json::parse(Ctl({"--json", "status"}).out)["result"]["log_level"], "debug");
}

TEST_F(EndToEnd, ConfigErrorStopsStartupWithLocation) {
  std::ofstream(config_) << "[camera]\ndriver = \"pattern\"\nrate_hz = \"fast\"\n";
  test_support::BackgroundProcess robotd({kRobotd, "--config", config_.string(), "--socket", socket_},
                                         dir_ / "robotd.log");
  auto status = robotd.Wait(milliseconds(5000));
  ASSERT_TRUE(status.has_value());
  EXPECT_EQ(*status, 2);
  EXPECT_NE(Log().find(config_.string() + ":3:"), std::string::npos) << Log();
  EXPECT_NE(Log().find("camera.rate_hz: must be a number"), std::string::npos) << Log();
}

TEST_F(EndToEnd, SecondDaemonOnSameSocketRefusesToStart) {
  StartDaemon();
  test_support::BackgroundProcess second({kRobotd, "--config", config_.string(), "--socket", socket_},
                                         dir_ / "second.log");
  auto status = second.Wait(milliseconds(5000));
  ASSERT_TRUE(status.has_value());
  EXPECT_EQ(*status, 1);
  EXPECT_NE(test_support::ReadFileText(dir_ / "second.log").find("already listening"), std::string::npos);
  EXPECT_EQ(Ctl({"status"}).exit_code, 0);  // the first one is unharmed
}

TEST_F(EndToEnd, ShippedDefaultConfigRunsTheSimulatedRobot) {
  config_ = std::filesystem::path(ROBOTD_SOURCE_DIR) / "config" / "robotd.toml";
  StartDaemon();
  json status = json::parse(Ctl({"--json", "status"}).out)["result"];
  for (const char* device : {"camera", "ptu", "base", "heading"}) {
    EXPECT_EQ(status["drivers"][device]["driver"], "sim") << device;
    EXPECT_TRUE(status["drivers"][device]["connected"].get<bool>()) << device;
  }
  EXPECT_EQ(status["drivers"]["camera"]["width_px"], 640);
}

TEST_F(EndToEnd, ManualPtuAndBaseControl) {
  WriteConfig("info", true,
              "[ptu]\ndriver = \"sim\"\n[base]\ndriver = \"sim\"\n[sim]\nworld = \"" +
                  std::string(ROBOTD_SOURCE_DIR) + "/config/worlds/square_room.toml\"\ntime_scale = 4.0\n");
  StartDaemon();
  auto move = Ctl({"ptu", "move", "--pan", "30", "--tilt", "-10", "--wait"});
  EXPECT_EQ(move.exit_code, 0) << move.err;
  EXPECT_NE(move.out.find("reached"), std::string::npos) << move.out;
  auto ptu = Ctl({"ptu", "status"});
  EXPECT_EQ(ptu.exit_code, 0) << ptu.err;
  EXPECT_NE(ptu.out.find("pan  29.98 deg"), std::string::npos) << ptu.out;  // nearest motor step to 30
  json ptu_json = json::parse(Ctl({"--json", "ptu", "status"}).out)["result"];
  const double step = ptu_json["limits"]["pan_resolution_deg"].get<double>();
  EXPECT_NEAR(ptu_json["pan_deg"].get<double>(), 30, step);
  EXPECT_NEAR(ptu_json["tilt_deg"].get<double>(), -10, step);
  auto too_far = Ctl({"ptu", "move", "--pan", "300"});
  EXPECT_EQ(too_far.exit_code, 1);
  EXPECT_NE(too_far.err.find("outside"), std::string::npos) << too_far.err;
  EXPECT_EQ(Ctl({"base", "drive", "--linear", "0.2", "--duration", "0.3"}).exit_code, 0);
  std::this_thread::sleep_for(milliseconds(500));
  auto base = Ctl({"--json", "base", "status"});
  ASSERT_EQ(base.exit_code, 0) << base.err;
  json result = json::parse(base.out)["result"];
  EXPECT_GT(result["odometry"]["x_m"].get<double>() * result["odometry"]["x_m"].get<double>() +
                result["odometry"]["y_m"].get<double>() * result["odometry"]["y_m"].get<double>(),
            0.01);
  EXPECT_FALSE(result["manual_drive"].get<bool>());  // the timed drive ended by itself
  EXPECT_EQ(Ctl({"base", "stop"}).exit_code, 0);
}

TEST_F(EndToEnd, RobotctlWithoutDaemonSaysSo) {
  auto result = Ctl({"status"});
  EXPECT_EQ(result.exit_code, 3);
  EXPECT_NE(result.err.find("cannot connect to robotd"), std::string::npos) << result.err;
}

}  // namespace daemon_end_to_end_test
}  // namespace robotd
