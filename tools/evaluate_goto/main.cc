// robotd-evaluate-goto: the longer go-to-node evaluation (issue 14), through a real robotd on the
// simulated robot with odometry noise and wheel slip on: runs from start poses near random spots
// of the world (random offset and heading) to random other spots of a map, and prints per run
// and overall: success, final true distance from the node, homing steps, time per step,
// panorama acquisition time.
//   robotd-evaluate-goto --robotd build/release/daemon/robotd --map data/map.rbtmap
//       --world config/worlds/multi_room.toml --runs 20 [--no-compass] [--home-vector alv|matched_alv]
//       [--homing-detectors HE]
// The map is copied into a temporary data directory (the original is never written).
// Exit status: 0 done (whatever the success rate), 1 failure to run, 2 usage error.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <stdexcept>
#include <thread>

#include "core/statistics.h"
#include "core/tool_main.h"
#include "daemon/client.h"
#include "drivers/sim/world_file.h"
#include "navigation/panorama.h"
#include "perception/features/detect_features.h"
#include "tools/child_process.h"

namespace {

using nlohmann::json;
using robotd::Median;
namespace fs = std::filesystem;

struct Run {
  std::string start_spot, goal;
  double x_m = 0, y_m = 0, theta_deg = 0;
  bool ok = false;
  std::string error;
  double error_m = NAN, time_s = 0, capture_s = 0;
  int steps = 0, captures = 0, hops = 0;
};

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Go-to-node runs through robotd on the simulated robot"};
  std::string robotd = "build/release/daemon/robotd", map_file, world_file = "config/worlds/multi_room.toml";
  std::string home_vector = "essential", homing_detectors, out_dir;
  int runs = 20, first_run = 1;
  uint64_t seed = 1;
  bool no_compass = false;
  double time_scale = 3, offset_m = 0.4, run_timeout_s = 1800, frame_timeout_s = 5;
  app.add_option("--robotd", robotd, "the daemon binary")->capture_default_str();
  app.add_option("--map", map_file, "map of the world (robotd-build-map)")
      ->required()
      ->check(CLI::ExistingFile);
  app.add_option("--world", world_file, "world file")->capture_default_str()->check(CLI::ExistingFile);
  app.add_option("--runs", runs, "number of goto runs")->capture_default_str();
  app.add_option("--first-run", first_run,
                 "start at this run of the seed's sequence: the earlier runs' starts and goals are drawn "
                 "and skipped, so runs N.. start and end where a full evaluation's do (the daemon's "
                 "homing randomness and the simulator's odometry noise start afresh, so they are not "
                 "bit-identical)")
      ->capture_default_str()
      ->check(CLI::Range(1, 100000));
  app.add_option("--seed", seed, "start poses, goals, homing randomness")->capture_default_str();
  app.add_flag("--no-compass", no_compass, "no heading device ([heading] driver = none)");
  app.add_option("--home-vector", home_vector, "essential, alv or matched_alv")->capture_default_str();
  // The run's config leaves [navigation] detectors at the daemon's default, so the node
  // panoramas hold only those: homing on another detector would find no features.
  const std::string panorama_detectors = robotd::navigation::PanoramaOptions{}.detectors;
  app.add_option("--homing-detectors", homing_detectors,
                 "[navigation.homing] detectors, among the panoramas' " + panorama_detectors +
                     ", e.g. HE (default: the daemon's)");
  app.add_option("--time-scale", time_scale, "simulated seconds per real second")->capture_default_str();
  app.add_option("--offset", offset_m, "largest distance of a start from its spot, metres")
      ->capture_default_str();
  app.add_option("--frame-timeout", frame_timeout_s,
                 "[navigation] frame_timeout_s: the simulated camera renders on the CPU, and on a loaded "
                 "machine a frame can take longer than the daemon's 1 s default")
      ->capture_default_str()
      ->check(CLI::Range(0.01, 60.0));
  app.add_option("--keep", out_dir, "keep the data directory (pictures, log) here");
  CLI11_PARSE(app, argc, argv);
  if (!homing_detectors.empty()) {
    try {
      const auto wanted = robotd::perception::ParseDetectorCombination(homing_detectors);
      const auto available = robotd::perception::ParseDetectorCombination(panorama_detectors);
      for (const auto detector : wanted)
        if (std::find(available.begin(), available.end(), detector) == available.end())
          throw std::invalid_argument(robotd::perception::FormatDetectorCombination({detector}) +
                                      " is not among the panoramas' detectors, " + panorama_detectors);
      homing_detectors = robotd::perception::FormatDetectorCombination(wanted);
    } catch (const std::invalid_argument& error) {
      std::fprintf(stderr, "robotd-evaluate-goto: --homing-detectors %s: %s\n", homing_detectors.c_str(),
                   error.what());
      return 2;
    }
  }

  return robotd::RunTool("robotd-evaluate-goto", [&]() -> int {
    const auto world = robotd::drivers::sim::LoadWorld(world_file);
    if (world.spots.size() < 2) throw std::invalid_argument("the world needs at least two spots");
    const fs::path dir =
        out_dir.empty() ? fs::temp_directory_path() / ("robotd-evaluate-goto-" + std::to_string(::getpid()))
                        : fs::path(out_dir);
    fs::create_directories(dir / "data");
    fs::copy_file(map_file, dir / "data" / "map.rbtmap", fs::copy_options::overwrite_existing);
    for (const char* ext : {".vtree", ".vtdb"}) {
      if (fs::exists(map_file + ext))
        fs::copy_file(map_file + ext, dir / "data" / (std::string("map.rbtmap") + ext),
                      fs::copy_options::overwrite_existing);
    }
    const fs::path config = dir / "robotd.toml";
    std::ofstream(config)
        << "[daemon]\nlog_level = \"info\"\n[camera]\ndriver = \"sim\"\n[ptu]\ndriver = \"sim\"\n"
        << "[base]\ndriver = \"sim\"\n"  // odometry noise and wheel slip: the driver's defaults
        << "[heading]\ndriver = \"" << (no_compass ? "none" : "sim") << "\"\n"
        << "[sim]\nworld = \"" << fs::absolute(world_file).string() << "\"\ntime_scale = " << time_scale
        << "\n[navigation]\nframe_timeout_s = " << frame_timeout_s
        << "\n[navigation.homing]\nhome_vector = \"" << home_vector << "\"\nseed = " << seed << "\n"
        << (homing_detectors.empty() ? "" : "detectors = \"" + homing_detectors + "\"\n");
    const fs::path socket = dir / "robotd.sock";
    const pid_t daemon =
        robotd::tools::SpawnLogged({robotd, "--config", config.string(), "--socket", socket.string(),
                                    "--data-dir", (dir / "data").string(), "--log-target", "stderr"},
                                   dir / "robotd.log");
    std::unique_ptr<robotd::Client> client;
    for (int i = 0; i < 300 && !client; ++i) {
      try {
        client = std::make_unique<robotd::Client>(socket);
      } catch (const robotd::ClientError&) {
        std::this_thread::sleep_for(std::chrono::milliseconds(100));
      }
    }
    if (!client) throw std::runtime_error("robotd did not come up; see " + (dir / "robotd.log").string());
    const auto timeout = std::chrono::milliseconds(10000);

    std::mt19937_64 random(seed);
    std::vector<Run> results;
    std::printf("%-3s %-14s %-14s %6s %6s %6s  %-8s %7s %5s %7s %7s\n", "run", "start near", "goal", "x_m",
                "y_m", "th_deg", "result", "err_m", "steps", "s/step", "pano_s");
    for (int r = 0; r < first_run - 1 + runs; ++r) {
      Run run;
      std::uniform_int_distribution<size_t> pick(0, world.spots.size() - 1);
      const size_t from = pick(random);
      size_t to = pick(random);
      while (to == from) to = pick(random);
      run.start_spot = world.spots[from].name;
      run.goal = world.spots[to].name;
      std::uniform_real_distribution<double> angle(-M_PI, M_PI), radius(0, offset_m);
      const double a = angle(random), d = radius(random);
      run.x_m = world.spots[from].pose.x_m + d * std::cos(a);
      run.y_m = world.spots[from].pose.y_m + d * std::sin(a);
      run.theta_deg = angle(random) * 180 / M_PI;
      if (r + 1 < first_run) continue;  // drawn as in a full evaluation, not driven
      json placed = client->Call("sim.place",
                                 {{"x_m", run.x_m}, {"y_m", run.y_m}, {"theta_deg", run.theta_deg}}, timeout);
      if (!placed.value("ok", false)) {
        run.error = "place: " + placed["error"].value("message", "");
      } else {
        json reply = client->Call("goto", {{"node", run.goal}}, timeout);
        if (!reply.value("ok", false)) throw std::runtime_error("goto refused: " + reply.dump());
        const uint64_t goal = reply["result"]["goal_id"].get<uint64_t>();
        const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(run_timeout_s);
        while (std::chrono::steady_clock::now() < deadline) {
          auto message = client->NextMessage(std::chrono::milliseconds(500));
          if (!message || message->value("event", "") != "nav") continue;
          const json& data = (*message)["data"];
          if (data.value("goal_id", uint64_t{0}) != goal) continue;
          const std::string state = data.value("state", "");
          if (state == "succeeded") {
            const json& result = data["result"];
            run.ok = true;
            run.error_m = result.value("true_error_m", NAN);
            run.steps = result.value("homing_steps", 0);
            run.time_s = result.value("time_s", 0.0);
            run.captures = result.value("captures", 0);
            run.capture_s = result.value("capture_s", 0.0);
            run.hops = static_cast<int>(result["path"].size()) - 1;
            break;
          }
          if (state == "failed" || state == "cancelled") {
            run.error = data.contains("error") ? data["error"].value("code", state) : state;
            break;
          }
        }
        if (!run.ok && run.error.empty()) {
          run.error = "timeout";
          client->Call("cancel", {{"goal_id", goal}}, timeout);
          std::this_thread::sleep_for(std::chrono::seconds(1));
        }
      }
      // In the simulator the true error is known also for a failed run.
      if (!run.ok) {
        json truth = client->Call("sim.pose", json::object(), timeout)["result"];
        const auto& node = world.spots[to].pose;
        run.error_m = std::hypot(truth.value("x_m", 0.0) - node.x_m, truth.value("y_m", 0.0) - node.y_m);
      }
      std::printf("%-3d %-14s %-14s %6.2f %6.2f %6.0f  %-8s %7.2f %5d %7.1f %7.1f\n", r + 1,
                  run.start_spot.c_str(), run.goal.c_str(), run.x_m, run.y_m, run.theta_deg,
                  run.ok ? "ok" : run.error.c_str(), run.error_m, run.steps,
                  run.steps > 0 ? run.time_s / run.steps : 0.0,
                  run.captures > 0 ? run.capture_s / run.captures : 0.0);
      std::fflush(stdout);
      results.push_back(run);
    }
    int ok = 0;
    std::vector<double> errors, per_step, per_pano;
    for (const Run& run : results) {
      if (!run.ok) continue;
      ++ok;
      errors.push_back(run.error_m);
      if (run.steps > 0) per_step.push_back(run.time_s / run.steps);
      if (run.captures > 0) per_pano.push_back(run.capture_s / run.captures);
    }
    std::printf(
        "\n%d/%zu succeeded (%.0f%%), final error median %.2f m, max %.2f m; simulated time per homing "
        "step median %.1f s, per panorama %.1f s (%s compass, home vector %s, homing detectors %s, "
        "time scale %g, seed %llu, runs %d-%d)\n",
        ok, results.size(), 100.0 * ok / std::max<size_t>(1, results.size()), Median(errors),
        errors.empty() ? NAN : *std::max_element(errors.begin(), errors.end()), Median(per_step),
        Median(per_pano), no_compass ? "no" : "with", home_vector.c_str(),
        homing_detectors.empty() ? "the daemon's default" : homing_detectors.c_str(), time_scale,
        static_cast<unsigned long long>(seed), first_run, first_run + runs - 1);
    ::kill(daemon, SIGTERM);
    ::waitpid(daemon, nullptr, 0);
    if (out_dir.empty()) fs::remove_all(dir);
    return 0;
  });
}
