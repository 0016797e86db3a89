// The daemon's main job end to end (issues 13 and 14), through robotd's and robotctl's own
// commands on the simulated robot in the default world: a map of five nodes built with
// map.add_node and map.link, the robot placed elsewhere, `robotctl localize` naming the right
// node, then `robotctl goto` to a node two or more hops away, ending within 0.5 m of the node's
// true position, with the path picture written.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <thread>

#include "tests/integration/support/daemon_under_test.h"

namespace robotd {
namespace goto_end_to_end_test {

using nlohmann::json;

struct Place {
  const char* name;
  double x_m, y_m, theta_deg;
};

// A chain of nodes 1 m apart in the office of config/worlds/multi_room.toml (x 0..4, y 2.2..5.6).
constexpr Place kNodes[] = {
    {"west", 0.9, 2.9, 90}, {"middle", 1.9, 2.9, 90}, {"east", 2.9, 2.9, 90}, {"east_north", 2.9, 3.9, 90},
    {"centre_north", 1.9, 3.9, 90}};

class GotoEndToEnd : public test_support::DaemonTest {
 protected:
  void SetUp() override {
    // The default world with a smaller camera image (a quarter of the pixels to render and
    // describe, for the sanitizer builds), MSER place features (the homing features), a brisk
    // pan-tilt unit, a 10 Hz camera (fewer frames rendered while nobody needs them) and the simulated
    // clock at three times real time (a shot may wait 6 simulated seconds, 2 real ones, for its
    // frame: a sanitizer build renders slowly).
    std::ofstream(config_) << "[daemon]\nlog_level = \"info\"\n"
                           << "[camera]\ndriver = \"sim\"\nrate_hz = 10\nwidth_px = 320\nheight_px = 240\nfocal_length_px = 386.25\n"
                           << "[ptu]\ndriver = \"sim\"\nspeed_steps_s = 2500\nacceleration_steps_s2 = 8000\n"
                           << "[base]\ndriver = \"sim\"\n[heading]\ndriver = \"sim\"\n"
                           << "[sim]\nworld = \"" << ROBOTD_SOURCE_DIR
                           << "/config/worlds/multi_room.toml\"\ntime_scale = 3.0\n"
                           << "[navigation]\ndetectors = \"M\"\nframe_timeout_s = 6\n"
                           << "[navigation.homing]\nrelocalize_moves = 1\n"
                           << "[recognition]\nenabled = false\n";  // not under test here; off to leave the CPU to navigation
    StartDaemon();
  }

  void TearDown() override { StopDaemon(); }

  void Place(double x_m, double y_m, double theta_deg) {
    auto placed = Ctl({"sim", "place", "--x", std::to_string(x_m), "--y", std::to_string(y_m), "--theta",
                       std::to_string(theta_deg)});
    ASSERT_EQ(placed.exit_code, 0) << placed.err;
  }

};

TEST_F(GotoEndToEnd, LocalizesThenDrivesToANodeThreeHopsAway) {
  for (const auto& node : kNodes) {
    Place(node.x_m, node.y_m, node.theta_deg);
    auto added = Ctl({"map", "add-node", node.name});
    ASSERT_EQ(added.exit_code, 0) << added.out << added.err << Log();
  }
  for (size_t i = 0; i + 1 < std::size(kNodes); ++i) {
    ASSERT_EQ(Ctl({"map", "link", kNodes[i].name, kNodes[i + 1].name}).exit_code, 0);
  }

  // Placed between "west" and "middle", turned away: localization names one of the two.
  Place(1.15, 3.15, 200);
  auto where = Ctl({"--json", "localize"});
  ASSERT_EQ(where.exit_code, 0) << where.out << Log();
  const json localized = LastEvent(where.out)["result"];
  const std::string at = localized["node"].get<std::string>();
  EXPECT_TRUE(at == "west" || at == "middle") << localized.dump();
  EXPECT_GT(localized["confidence"].get<double>(), 0.0);
  // The visual compass: the robot is turned 110 degrees from the nodes' heading.
  EXPECT_NEAR(localized["yaw_deg"].get<double>(), 110.0, 5.0) << localized.dump();

  // "east_north" is two hops from "middle" and three from "west".
  auto go = Ctl({"--json", "goto", "east_north", "--wait", "--wait-timeout", "1500"});
  const json done = LastEvent(go.out);
  ASSERT_EQ(go.exit_code, 0) << done.dump() << "\n" << Log();
  const json& result = done["result"];
  EXPECT_GE(result["path"].size(), 3u) << result.dump();
  EXPECT_EQ(result["path"].back(), "east_north");
  const json truth = json::parse(Ctl({"--json", "sim", "pose"}).out)["result"];
  EXPECT_LT(std::hypot(truth["x_m"].get<double>() - 2.9, truth["y_m"].get<double>() - 3.9), 0.5) << truth.dump();
  EXPECT_LT(result["true_error_m"].get<double>(), 0.5) << result.dump();
  EXPECT_FALSE(cv::imread(result["picture"].get<std::string>()).empty());
  // Progress came as it happened: the start localization, homing steps, arrivals at each node.
  EXPECT_NE(go.out.find("\"phase\":\"localized\""), std::string::npos);
  EXPECT_NE(go.out.find("\"phase\":\"approach\""), std::string::npos);
  EXPECT_NE(go.out.find("\"home_vector\""), std::string::npos);
  EXPECT_NE(go.out.find("\"phase\":\"arrived\""), std::string::npos);
}

TEST_F(GotoEndToEnd, GotoFailsClearlyWithoutAMapOrAPath) {
  auto none = Ctl({"goto", "kitchen", "--wait"});
  EXPECT_EQ(none.exit_code, 1);
  EXPECT_NE(none.out.find("no_map"), std::string::npos) << none.out;
  auto nowhere = Ctl({"--json", "localize"});
  EXPECT_EQ(nowhere.exit_code, 1);
  EXPECT_NE(nowhere.out.find("no_map"), std::string::npos) << nowhere.out;
  Place(1.9, 2.9, 90);
  ASSERT_EQ(Ctl({"map", "add-node", "alone"}).exit_code, 0) << Log();
  auto unknown = Ctl({"goto", "kitchen", "--wait"});
  EXPECT_EQ(unknown.exit_code, 1);
  EXPECT_NE(unknown.out.find("no_path"), std::string::npos) << unknown.out;

  // In another room nothing matches: one short move, a second look, then not_localized.
  Place(6.5, -1.4, 30);
  // The wait gives up well inside ctest's 300 s, so a goal that never ends fails here with the
  // events and the log instead of a bare timeout (it takes 10-30 s, under TSan too).
  auto lost = Ctl({"--json", "goto", "alone", "--wait", "--wait-timeout", "200"});
  EXPECT_EQ(lost.exit_code, 1) << lost.out << Log();
  EXPECT_NE(lost.out.find("\"phase\":\"relocalize\""), std::string::npos) << lost.out;
  EXPECT_NE(lost.out.find("not_localized"), std::string::npos) << lost.out << lost.err << Log();
  EXPECT_NE(lost.out.find("also after 1 short move"), std::string::npos) << lost.out;
  const json moved = json::parse(Ctl({"--json", "sim", "pose"}).out)["result"];
  EXPECT_GT(std::hypot(moved["x_m"].get<double>() - 6.5, moved["y_m"].get<double>() + 1.4), 0.1) << moved.dump();

  // A goto can be cancelled at any step: the goal ends cancelled, the base stands still, and the
  // devices are free again.
  Place(1.4, 3.3, 0);
  auto accepted = Ctl({"--json", "goto", "alone"});
  ASSERT_EQ(accepted.exit_code, 0) << accepted.err;
  const uint64_t goal = json::parse(accepted.out)["result"]["goal_id"].get<uint64_t>();
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  ASSERT_EQ(Ctl({"cancel", std::to_string(goal)}).exit_code, 0);
  json navigator;
  for (int i = 0; i < 200; ++i) {
    navigator = json::parse(Ctl({"--json", "status"}).out)["result"]["navigator"];
    if (navigator["state"] == "idle") break;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  EXPECT_EQ(navigator["last_goal"]["state"], "cancelled") << navigator.dump();
  const json base = json::parse(Ctl({"--json", "base", "status"}).out)["result"];
  EXPECT_NEAR(base["linear_mps"].get<double>(), 0.0, 1e-3) << base.dump();
  EXPECT_EQ(Ctl({"base", "drive", "--linear", "0", "--duration", "0.1"}).exit_code, 0);
}

}  // namespace goto_end_to_end_test
}  // namespace robotd
