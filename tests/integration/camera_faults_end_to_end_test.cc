// The camera part of the fault acceptance (issue 17), through the real robotd and robotctl on the
// simulated robot: the mock camera is told to stall, to deliver frames of the wrong size, or to
// vanish (`sim.camera_fault`), and the daemon reports each in `status` and on the "stats" stream,
// keeps serving, drops the bad frames, fails a goal that needs the camera with the reason (the
// base stopped), and recovers when the camera is healed, without a restart.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>
#include <thread>

#include "navigation/topological_map.h"
#include "support/random_descriptors.h"
#include "tests/integration/support/daemon_under_test.h"

namespace robotd {
namespace camera_faults_end_to_end_test {

using nlohmann::json;
using std::chrono::milliseconds;
using test_support::kRobotctl;

class CameraFaults : public test_support::DaemonTest {
 protected:
  // The simulated robot in the square room with a small, wide camera (111 degrees: 4 shots per
  // panorama, cheap to render under the sanitizers), a brisk pan-tilt unit, the simulated clock at
  // twice real time, MSER place features and recognition off. Stats come only every 30 s on their
  // own: a stats event within a few seconds is one the camera's change sent.
  void WriteConfig(const std::string& extra = "") {
    std::ofstream(config_) << "[daemon]\nlog_level = \"info\"\n"
                           << "[scheduler]\nstats_period_s = 30\n"
                           << "[camera]\ndriver = \"sim\"\nrate_hz = 15\nwidth_px = 160\nheight_px = 120\n"
                           << "focal_length_px = 55\n"
                           << "[ptu]\ndriver = \"sim\"\nspeed_steps_s = 3000\nacceleration_steps_s2 = 10000\n"
                           << "[base]\ndriver = \"sim\"\n[heading]\ndriver = \"sim\"\n"
                           << "[sim]\nworld = \"" << ROBOTD_SOURCE_DIR
                           << "/config/worlds/square_room.toml\"\ntime_scale = 2.0\n"
                           << "[navigation]\ndetectors = \"M\"\noverlap = 0.1\nframe_timeout_s = 5\n"
                           << "[recognition]\nenabled = false\n"
                           << extra;
  }

  json Status() {
    auto result = Ctl({"--json", "status"});
    EXPECT_EQ(result.exit_code, 0) << result.err;
    return json::parse(result.out)["result"];
  }
  json Health() { return Status()["stats"]["camera"]["health"]; }
  // Polls `status` (the daemon answering throughout) until the camera feed's state is `state`.
  bool WaitForState(const std::string& state, double seconds = 10) {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
    while (std::chrono::steady_clock::now() < deadline) {
      if (Health().value("state", "") == state) return true;
      std::this_thread::sleep_for(milliseconds(50));
    }
    return false;
  }
  void Inject(const std::string& mode) {
    auto result = Ctl({"sim", "camera-fault", mode});
    ASSERT_EQ(result.exit_code, 0) << result.err;
  }

  // `robotctl --json watch stats` in the background; its lines are read from a file.
  void WatchStats() {
    watch_ = std::make_unique<test_support::BackgroundProcess>(
        std::vector<std::string>{kRobotctl, "--socket", socket_, "--json", "watch", "stats"},
        dir_ / "watch.log");
    // Subscribed once the daemon counts a second client.
    for (int i = 0; i < 200 && Status()["stats"]["server"]["clients"].get<int>() < 2; ++i) {
      std::this_thread::sleep_for(milliseconds(10));
    }
  }
  // The first stats event whose camera state is `state`, waiting at most `seconds`; null if none.
  json WaitForStatsEvent(const std::string& state, double seconds = 5) {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
    while (std::chrono::steady_clock::now() < deadline) {
      std::istringstream lines(test_support::ReadFileText(dir_ / "watch.log"));
      for (std::string line; std::getline(lines, line);) {
        const json event = json::parse(line, nullptr, false);
        if (event.is_discarded() || event.value("event", "") != "stats") continue;
        if (event["data"]["camera"]["health"].value("state", "") == state) return event["data"];
      }
      std::this_thread::sleep_for(milliseconds(20));
    }
    return nullptr;
  }

  std::unique_ptr<test_support::BackgroundProcess> watch_;
};

TEST_F(CameraFaults, AStalledCameraIsReportedInStatusAndOnTheStatsStreamAndRecovers) {
  WriteConfig();
  StartDaemon();
  ASSERT_TRUE(WaitForState("streaming")) << Health().dump() << Log();
  WatchStats();
  auto unknown = Ctl({"sim", "camera-fault", "melt"});
  EXPECT_EQ(unknown.exit_code, 1);
  EXPECT_NE(unknown.err.find("stall, wrong_size, vanish"), std::string::npos) << unknown.err;

  const auto injected = std::chrono::steady_clock::now();
  Inject("stall");
  const json event = WaitForStatsEvent("stalled");
  ASSERT_FALSE(event.is_null()) << test_support::ReadFileText(dir_ / "watch.log") << Log();
  const double after_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - injected).count();
  EXPECT_LT(after_s, 4.0);  // 1 s without frames, then at once (not at the 30 s stats period)
  EXPECT_NE(event["camera"]["health"]["last_error"].get<std::string>().find("no frame for"),
            std::string::npos)
      << event.dump();
  const json health = Health();
  EXPECT_EQ(health["state"], "stalled");
  EXPECT_TRUE(health["frames_missing_since"].is_string()) << health.dump();
  EXPECT_GE(health["seconds_since_frame"].get<double>(), 1.0);
  // The camera itself still answers: a stall is not a disconnect.
  EXPECT_TRUE(Status()["drivers"]["camera"]["connected"].get<bool>());
  const uint64_t frames = Status()["stats"]["camera"]["frames"].get<uint64_t>();
  std::this_thread::sleep_for(milliseconds(300));
  EXPECT_EQ(Status()["stats"]["camera"]["frames"].get<uint64_t>(), frames);
  // Human-readable status says so too.
  auto text = Ctl({"status"});
  EXPECT_NE(text.out.find("camera feed STALLED since"), std::string::npos) << text.out;

  Inject("none");
  ASSERT_FALSE(WaitForStatsEvent("streaming").is_null()) << test_support::ReadFileText(dir_ / "watch.log");
  ASSERT_TRUE(WaitForState("streaming")) << Health().dump();
  EXPECT_GT(Status()["stats"]["camera"]["frames"].get<uint64_t>(), frames);
  EXPECT_TRUE(Health()["frames_missing_since"].is_null());
  EXPECT_EQ(Health()["faults"].get<int>(), 1);
}

TEST_F(CameraFaults, WrongSizeFramesAreDroppedAndAPanoramaFailsWithTheReason) {
  WriteConfig();
  StartDaemon();
  ASSERT_TRUE(WaitForState("streaming")) << Health().dump() << Log();
  Inject("wrong_size");
  ASSERT_TRUE(WaitForState("wrong_size")) << Health().dump();
  const json before = Status()["stats"];
  std::this_thread::sleep_for(milliseconds(400));
  const json after = Status()["stats"];
  // The camera keeps sending (counted), nothing reaches recognition or the navigator.
  EXPECT_GT(after["camera"]["health"]["wrong_size_frames"].get<int>(),
            before["camera"]["health"]["wrong_size_frames"].get<int>());
  EXPECT_EQ(after["camera"]["frames"], before["camera"]["frames"]);
  EXPECT_EQ(after["scheduler"]["frames_seen"], before["scheduler"]["frames_seen"]);
  const std::string error = after["camera"]["health"]["last_error"].get<std::string>();
  EXPECT_NE(error.find("160x60, the camera negotiated 160x120"), std::string::npos) << error;

  const auto start = std::chrono::steady_clock::now();
  auto panorama = Ctl({"--json", "panorama"});
  const double took_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_EQ(panorama.exit_code, 1) << panorama.out;
  const json done = LastEvent(panorama.out);
  EXPECT_EQ(done.value("state", ""), "failed") << panorama.out;
  EXPECT_EQ(done["error"].value("code", ""), "device_error") << done.dump();
  EXPECT_NE(done["error"].value("message", "").find("wrong_size"), std::string::npos) << done.dump();
  EXPECT_LT(took_s, 5.0);  // not the 5 s frame timeout of a shot: the camera's state decides

  Inject("none");
  ASSERT_TRUE(WaitForState("streaming")) << Health().dump();
  EXPECT_GT(Status()["stats"]["scheduler"]["frames_seen"].get<int>(),
            after["scheduler"]["frames_seen"].get<int>());
}

TEST_F(CameraFaults, AVanishedCameraIsDisconnectedOthersAreServedAndItReconnectsWhenBack) {
  WriteConfig();
  StartDaemon();
  ASSERT_TRUE(WaitForState("streaming")) << Health().dump() << Log();
  WatchStats();
  Inject("vanish");
  ASSERT_FALSE(WaitForStatsEvent("disconnected").is_null()) << test_support::ReadFileText(dir_ / "watch.log");
  const json camera = Status()["drivers"]["camera"];
  EXPECT_FALSE(camera["connected"].get<bool>()) << camera.dump();
  EXPECT_NE(camera["last_error"].get<std::string>().find("vanish"), std::string::npos) << camera.dump();
  EXPECT_GE(camera["errors"].get<int>(), 1);
  EXPECT_EQ(Health()["state"], "disconnected");
  // Everything else is served meanwhile, and a goal that needs a frame fails with the reason.
  EXPECT_EQ(Ctl({"ptu", "move", "--pan", "20", "--wait"}).exit_code, 0);
  EXPECT_EQ(Ctl({"base", "status"}).exit_code, 0);
  auto add = Ctl({"--json", "map", "add-node", "here"});
  EXPECT_EQ(add.exit_code, 1);
  const json failed = LastEvent(add.out);
  EXPECT_EQ(failed["error"].value("code", ""), "device_error") << add.out;
  EXPECT_NE(failed["error"].value("message", "").find("disconnected"), std::string::npos) << add.out;
  EXPECT_EQ(json::parse(Ctl({"--json", "map", "list"}).out)["result"]["nodes"].size(), 0u);
  // Still gone after more than one reconnect interval (0.5 s): the attempts fail while it is away.
  std::this_thread::sleep_for(milliseconds(700));
  EXPECT_FALSE(Status()["drivers"]["camera"]["connected"].get<bool>());

  Inject("none");
  ASSERT_FALSE(WaitForStatsEvent("streaming").is_null())
      << test_support::ReadFileText(dir_ / "watch.log") << Log();
  const json back = Status()["drivers"]["camera"];
  EXPECT_TRUE(back["connected"].get<bool>()) << back.dump();
  EXPECT_GE(back["reconnects"].get<int>(), 1) << back.dump();
  EXPECT_TRUE(back["last_error"].get<std::string>().empty()) << back.dump();
  EXPECT_NE(Log().find("frames again"), std::string::npos);
}

// A goto that has to drive while the camera goes: the goal fails with the camera's reason and the
// base stops at once (it does not finish its move blind). The map holds two nodes of random
// features, so the start localization fails and the goal drives a long relocalization move: the
// fault comes during that move.
TEST_F(CameraFaults, AGotoWhoseCameraVanishesMidMoveFailsAndStopsTheBase) {
  WriteConfig(
      "[navigation.homing]\nrelocalize_moves = 1\nrelocalize_step_m = 1.0\nspeed_mps = 0.3\n"
      "turn_rate_deg_s = 180\n");
  navigation::TopologicalMap map;
  std::mt19937_64 random(3);
  for (const char* name : {"far_a", "far_b"}) {
    navigation::MapNode node;
    node.name = name;
    node.signature.detectors = "M";
    node.signature.focal_length_px = 55;
    node.signature.descriptors = test_support::RandomUnitDescriptors(150, random());
    for (int i = 0; i < 150; ++i) {
      navigation::PlaceFeature feature;
      feature.bearing_rad = std::uniform_real_distribution<double>(-M_PI, M_PI)(random);
      feature.elevation_rad = std::uniform_real_distribution<double>(-0.3, 0.3)(random);
      feature.scale_px = 3;
      feature.detector = perception::DetectorKind::kMser;
      node.signature.features.push_back(feature);
    }
    node.pose_hint = {std::string(name) == "far_a" ? 10.0 : 12.0, 10.0, 0.0};
    map.AddNode(std::move(node));
  }
  map.Link("far_a", "far_b");
  std::filesystem::create_directories(dir_ / "data");
  map.Save(dir_ / "data" / "map.rbtmap");
  StartDaemon();
  ASSERT_TRUE(WaitForState("streaming")) << Health().dump() << Log();

  const json start = json::parse(Ctl({"--json", "sim", "pose"}).out)["result"];
  test_support::BackgroundProcess go({kRobotctl, "--socket", socket_, "--json", "goto", "far_b", "--wait"},
                                     dir_ / "goto.log");
  auto goto_log = [&] { return test_support::ReadFileText(dir_ / "goto.log"); };
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (goto_log().find("\"relocalize\"") == std::string::npos &&
         std::chrono::steady_clock::now() < deadline && !go.Wait(milliseconds(20)).has_value()) {
  }
  ASSERT_NE(goto_log().find("\"relocalize\""), std::string::npos) << goto_log() << Log();
  auto moving = [&] {
    const json base = json::parse(Ctl({"--json", "base", "status"}).out)["result"];
    return std::abs(base["linear_mps"].get<double>()) > 0.02 ||
           std::abs(base["angular_dps"].get<double>()) > 2;
  };
  bool was_moving = false;
  for (int i = 0; i < 100 && !(was_moving = moving()); ++i) std::this_thread::sleep_for(milliseconds(20));
  ASSERT_TRUE(was_moving) << goto_log();

  const auto injected = std::chrono::steady_clock::now();
  Inject("vanish");
  const std::optional<int> exit = go.Wait(milliseconds(10000));
  ASSERT_TRUE(exit.has_value()) << goto_log();
  const double took_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - injected).count();
  EXPECT_EQ(*exit, 1);
  const json failed = LastEvent(goto_log());
  EXPECT_EQ(failed.value("state", ""), "failed") << goto_log();
  EXPECT_EQ(failed["error"].value("code", ""), "device_error") << failed.dump();
  EXPECT_NE(failed["error"].value("message", "").find("camera is disconnected"), std::string::npos)
      << failed.dump();
  // 0.5 s of grace, not the rest of the move (a turn, then 1 m at 0.3 m/s: 1.7 s of real time at
  // time_scale 2).
  EXPECT_LT(took_s, 1.6);
  // The base was told to stop: it is at rest once its deceleration ramp is over (from 180 deg/s at
  // 100 deg/s^2: 0.9 s of real time), and stays where it is.
  json base;
  for (int i = 0; i < 60; ++i) {
    base = json::parse(Ctl({"--json", "base", "status"}).out)["result"];
    if (std::abs(base["linear_mps"].get<double>()) < 1e-3 &&
        std::abs(base["angular_dps"].get<double>()) < 0.1)
      break;
    std::this_thread::sleep_for(milliseconds(50));
  }
  EXPECT_NEAR(base["linear_mps"].get<double>(), 0.0, 1e-3) << base.dump();
  EXPECT_NEAR(base["angular_dps"].get<double>(), 0.0, 0.1) << base.dump();
  const json pose = json::parse(Ctl({"--json", "sim", "pose"}).out)["result"];
  std::this_thread::sleep_for(milliseconds(300));
  const json later = json::parse(Ctl({"--json", "sim", "pose"}).out)["result"];
  EXPECT_NEAR(later["x_m"].get<double>(), pose["x_m"].get<double>(), 1e-3);
  EXPECT_NEAR(later["y_m"].get<double>(), pose["y_m"].get<double>(), 1e-3);
  // Far short of the 1 m the move would have driven.
  EXPECT_LT(std::hypot(later["x_m"].get<double>() - start["x_m"].get<double>(),
                       later["y_m"].get<double>() - start["y_m"].get<double>()),
            0.5)
      << start.dump() << " " << later.dump();
  EXPECT_EQ(Status()["navigator"]["state"], "idle");
}

}  // namespace camera_faults_end_to_end_test
}  // namespace robotd
