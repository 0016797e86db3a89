// robotd-soak: the daemon's full pipeline on the simulated world for a long time (issue 17): a
// real robotd with recognition on (SIFT models built from the world's posters) and a map of two
// nearby spots (built through the daemon's own map.add_node), repeated gotos between them with a
// pause for recognition in between, a client polling `status` every second and a subscriber to
// every stream. Every few seconds it samples the daemon's resident memory, threads, open files
// and CPU and the status latency, prints a row, and at the end a verdict: the RSS slope per 10
// minutes after the warm-up and the status latency p50/p99 of the first fifth against the last.
//   robotd-soak --robotd build/release/daemon/robotd --world config/worlds/multi_room.toml --minutes 30
// Exit status: 0 flat (within the bounds), 1 a bound exceeded or the run failed (daemon died, a
// client lost its connection, no goto finished), 2 usage error.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <sstream>
#include <thread>

#include "core/statistics.h"
#include "core/tool_main.h"
#include "daemon/client.h"
#include "tools/child_process.h"
#include "tools/soak/soak_verdict.h"

namespace {

using nlohmann::json;
using Clock = std::chrono::steady_clock;
using std::chrono::milliseconds;
namespace fs = std::filesystem;
namespace soak = robotd::tools::soak;

// What /proc says about the daemon.
struct ProcessSample {
  double rss_mib = 0;
  int threads = 0, open_files = 0;
  double cpu_s = 0;  // user + system since start
  bool alive = false;
};

ProcessSample SampleProcess(pid_t pid) {
  ProcessSample sample;
  const fs::path proc = "/proc/" + std::to_string(pid);
  std::ifstream status(proc / "status");
  for (std::string line; std::getline(status, line);) {
    if (line.rfind("VmRSS:", 0) == 0) sample.rss_mib = std::stod(line.substr(6)) / 1024;
    if (line.rfind("Threads:", 0) == 0) sample.threads = std::stoi(line.substr(8));
    if (line.rfind("State:", 0) == 0) sample.alive = line.find('Z') == std::string::npos;
  }
  std::error_code ec;
  for (auto it = fs::directory_iterator(proc / "fd", ec); !ec && it != fs::directory_iterator();
       it.increment(ec)) {
    ++sample.open_files;
  }
  std::ifstream stat(proc / "stat");
  std::string text((std::istreambuf_iterator<char>(stat)), std::istreambuf_iterator<char>());
  const size_t close = text.rfind(')');
  if (close != std::string::npos) {
    std::istringstream fields(text.substr(close + 2));
    std::string field;
    double utime = 0, stime = 0;
    for (int i = 3; fields >> field && i <= 15; ++i) {  // fields 14 and 15: utime, stime in ticks
      if (i == 14) utime = std::stod(field);
      if (i == 15) stime = std::stod(field);
    }
    sample.cpu_s = (utime + stime) / static_cast<double>(::sysconf(_SC_CLK_TCK));
  }
  return sample;
}

// What the clients measured, shared with the sampling loop.
struct Measurements {
  std::mutex mutex;
  std::vector<soak::TimedValue> status_ms;  // one per status request
  std::vector<soak::TimedValue> goto_reply_ms;
  int gotos_succeeded = 0, gotos_failed = 0, gotos_timed_out = 0, unhealthy = 0;
  int events = 0, detections = 0;
  double recognition_p50_ms = 0;  // the scheduler's exposure-to-result latency, from the last stats event
  int64_t frames_processed = 0;
  std::vector<std::string> errors;

  void Error(const std::string& what) {
    std::lock_guard lock(mutex);
    if (errors.size() < 20) errors.push_back(what);
  }
};

// Waits for the final event of goal `goal` on `client`; the state, or "" after `timeout_s`.
std::string AwaitGoal(robotd::Client& client, uint64_t goal, double timeout_s, const std::atomic<bool>* stop,
                      json* final_event = nullptr) {
  const auto deadline = Clock::now() + std::chrono::duration<double>(timeout_s);
  while (Clock::now() < deadline && !(stop && stop->load())) {
    std::optional<json> message = client.NextMessage(milliseconds(250));
    if (!message || message->value("event", "") != "nav") continue;
    const json& data = (*message)["data"];
    if (data.value("goal_id", uint64_t{0}) != goal) continue;
    const std::string state = data.value("state", "");
    if (state == "succeeded" || state == "failed" || state == "cancelled") {
      if (final_event) *final_event = data;
      return state;
    }
  }
  return "";
}

double SinceMs(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Soak run of robotd's full pipeline on the simulated world"};
  std::string robotd = "build/release/daemon/robotd", world_file = "config/worlds/multi_room.toml", keep_dir;
  std::vector<std::string> spots = {"office", "office_desk"};
  double minutes = 30, sample_s = 10, time_scale = 3, pause_s = 10, goal_timeout_s = 300;
  soak::SoakBounds bounds;
  app.add_option("--robotd", robotd, "the daemon binary")->capture_default_str()->check(CLI::ExistingFile);
  app.add_option("--world", world_file, "world file")->capture_default_str()->check(CLI::ExistingFile);
  app.add_option("--minutes", minutes, "length of the measured run")
      ->capture_default_str()
      ->check(CLI::Range(0.5, 1e4));
  app.add_option("--sample", sample_s, "seconds between rows of the table")
      ->capture_default_str()
      ->check(CLI::Range(1.0, 600.0));
  app.add_option("--spots", spots, "the two spots of the world the gotos alternate between")
      ->capture_default_str()
      ->expected(2);
  app.add_option("--time-scale", time_scale, "simulated seconds per real second")->capture_default_str();
  app.add_option("--pause", pause_s, "seconds between gotos (recognition runs; it pauses during a goal)")
      ->capture_default_str();
  app.add_option("--goal-timeout", goal_timeout_s, "a goto running longer is cancelled (seconds)")
      ->capture_default_str();
  app.add_option("--max-rss-slope", bounds.max_rss_slope_mib_per_10min, "bound: MiB per 10 min")
      ->capture_default_str();
  app.add_option("--max-latency-ratio", bounds.max_latency_ratio, "bound: last fifth over first fifth")
      ->capture_default_str();
  app.add_option("--latency-slack", bounds.latency_slack_ms, "bound: ms added to the ratio's bound")
      ->capture_default_str();
  app.add_option("--keep", keep_dir, "keep the data directory (log, map) here");
  CLI11_PARSE(app, argc, argv);

  return robotd::RunTool("robotd-soak", [&]() -> int {
    bounds.Check();
    const fs::path dir = keep_dir.empty()
                             ? fs::temp_directory_path() / ("robotd-soak-" + std::to_string(::getpid()))
                             : fs::path(keep_dir);
    fs::create_directories(dir / "data");
    // The simulated robot with small frames at 10 Hz (a shared 2-core machine renders and
    // describes them), SIFT recognition with one worker, MSER place features for homing.
    const fs::path config = dir / "robotd.toml";
    std::ofstream(config)
        << "[daemon]\nlog_level = \"info\"\n[scheduler]\nstats_period_s = 1\n"
        << "[recognition]\nenabled = true\npolicy = \"sift\"\nworkers = 1\nbuild_from_world = true\n"
        << "[camera]\ndriver = \"sim\"\nrate_hz = 10\nwidth_px = 320\nheight_px = 240\n"
        << "focal_length_px = 386.25\n"
        << "[ptu]\ndriver = \"sim\"\nspeed_steps_s = 2500\nacceleration_steps_s2 = 8000\n"
        << "[base]\ndriver = \"sim\"\n[heading]\ndriver = \"sim\"\n"
        << "[sim]\nworld = \"" << fs::absolute(world_file).string() << "\"\ntime_scale = " << time_scale
        << "\n[navigation]\ndetectors = \"M\"\nframe_timeout_s = 6\n";
    const fs::path socket = dir / "robotd.sock", log = dir / "robotd.log";
    const auto started = Clock::now();
    const pid_t daemon =
        robotd::tools::SpawnLogged({robotd, "--config", config.string(), "--socket", socket.string(),
                                    "--data-dir", (dir / "data").string(), "--log-target", "stderr"},
                                   log);
    std::unique_ptr<robotd::Client> control;
    for (int i = 0; i < 300 && !control; ++i) {
      try {
        control = std::make_unique<robotd::Client>(socket);
      } catch (const robotd::ClientError&) {
        std::this_thread::sleep_for(milliseconds(100));
      }
    }
    if (!control) throw std::runtime_error("robotd did not come up; see " + log.string());
    const milliseconds timeout(10000);

    // Warm-up: the models are built, then the map (a panorama at each spot, one link).
    for (int i = 0;; ++i) {
      const json status = control->Call("status", json::object(), timeout);
      const std::string state = status["result"]["recognition"].value("state", "");
      if (state == "ready") break;
      if (state == "off" || i > 600)
        throw std::runtime_error("recognition did not get ready: " + status["result"]["recognition"].dump());
      std::this_thread::sleep_for(milliseconds(200));
    }
    for (const std::string& spot : spots) {
      const json placed = control->Call("sim.place", {{"spot", spot}}, timeout);
      if (!placed.value("ok", false)) throw std::runtime_error("sim.place " + spot + ": " + placed.dump());
      const json added = control->Call("map.add_node", {{"name", spot}}, timeout);
      if (!added.value("ok", false)) throw std::runtime_error("map.add_node " + spot + ": " + added.dump());
      json final_event;
      const std::string state = AwaitGoal(*control, added["result"]["goal_id"].get<uint64_t>(),
                                          goal_timeout_s, nullptr, &final_event);
      if (state != "succeeded") throw std::runtime_error("map.add_node " + spot + ": " + final_event.dump());
    }
    const json linked = control->Call("map.link", {{"from", spots[0]}, {"to", spots[1]}}, timeout);
    if (!linked.value("ok", false)) throw std::runtime_error("map.link: " + linked.dump());
    // The first goto is warm-up too: its localization trains the map's vocabulary tree and its
    // goal thread makes the allocator's arenas that every later goal reuses.
    {
      const json reply = control->Call("goto", {{"node", spots[0]}}, timeout);
      if (!reply.value("ok", false)) throw std::runtime_error("goto " + spots[0] + ": " + reply.dump());
      json final_event;
      const std::string state = AwaitGoal(*control, reply["result"]["goal_id"].get<uint64_t>(),
                                          goal_timeout_s, nullptr, &final_event);
      if (state.empty()) throw std::runtime_error("the warm-up goto to " + spots[0] + " did not end");
    }
    const double warm_up_s = std::chrono::duration<double>(Clock::now() - started).count();
    std::printf(
        "robotd-soak: daemon pid %d, warm-up %.0f s (models, map of %s and %s, a goto); measuring %.1f min\n",
        static_cast<int>(daemon), warm_up_s, spots[0].c_str(), spots[1].c_str(), minutes);

    Measurements m;
    std::atomic<bool> stop{false};
    const auto t0 = Clock::now();
    auto now_s = [&] { return std::chrono::duration<double>(Clock::now() - t0).count(); };

    // Repeated gotos, alternating between the two spots.
    std::thread goals([&] {
      try {
        robotd::Client client(socket);
        for (size_t k = 0; !stop.load(); ++k) {
          const std::string& node = spots[(k + 1) % 2];  // the warm-up ended at spots[0]
          const auto sent = Clock::now();
          const json reply = client.Call("goto", {{"node", node}}, timeout);
          {
            std::lock_guard lock(m.mutex);
            m.goto_reply_ms.push_back({now_s(), SinceMs(sent)});
          }
          if (!reply.value("ok", false)) {
            m.Error("goto refused: " + reply.dump());
            std::this_thread::sleep_for(std::chrono::seconds(1));
            continue;
          }
          const uint64_t goal = reply["result"]["goal_id"].get<uint64_t>();
          std::string state = AwaitGoal(client, goal, goal_timeout_s, &stop);
          const bool cut = state.empty() && stop.load();  // the run ended during the goal: not counted
          if (state.empty()) {
            client.Call("cancel", {{"goal_id", goal}}, timeout);
            state = AwaitGoal(client, goal, 30, nullptr);
            if (state.empty()) m.Error("goal " + std::to_string(goal) + " did not end after cancel");
          }
          {
            std::lock_guard lock(m.mutex);
            if (state == "succeeded")
              ++m.gotos_succeeded;
            else if (state == "failed")
              ++m.gotos_failed;
            else if (!cut)
              ++m.gotos_timed_out;  // cancelled over the goal timeout
          }
          for (int i = 0; i < pause_s * 10 && !stop.load(); ++i)
            std::this_thread::sleep_for(milliseconds(100));
        }
      } catch (const std::exception& error) {
        m.Error(std::string("goto client: ") + error.what());
      }
    });
    // `status` every second.
    std::thread poller([&] {
      try {
        robotd::Client client(socket);
        while (!stop.load()) {
          const auto sent = Clock::now();
          const json reply = client.Call("status", json::object(), timeout);
          const double ms = SinceMs(sent);
          {
            std::lock_guard lock(m.mutex);
            m.status_ms.push_back({now_s(), ms});
            if (!reply.value("ok", false) || !reply["result"].value("healthy", false)) ++m.unhealthy;
          }
          std::this_thread::sleep_until(sent + milliseconds(1000));
        }
      } catch (const std::exception& error) {
        m.Error(std::string("status client: ") + error.what());
      }
    });
    // A subscriber to every stream, reading all of it.
    std::thread subscriber([&] {
      try {
        robotd::Client client(socket);
        const json reply = client.Call("subscribe", {{"streams", {"stats", "nav", "detections"}}}, timeout);
        if (!reply.value("ok", false)) throw std::runtime_error(reply.dump());
        while (!stop.load()) {
          std::optional<json> message = client.NextMessage(milliseconds(250));
          if (!message || !message->contains("event")) continue;
          std::lock_guard lock(m.mutex);
          ++m.events;
          const std::string stream = (*message)["event"];
          if (stream == "detections") ++m.detections;
          if (stream == "stats") {
            const json& scheduler = (*message)["data"]["scheduler"];
            m.frames_processed = scheduler.value("frames_processed", int64_t{0});
            if (scheduler.contains("latency_ms") && scheduler["latency_ms"].is_object())
              m.recognition_p50_ms = scheduler["latency_ms"].value("p50", 0.0);
          }
        }
      } catch (const std::exception& error) {
        m.Error(std::string("subscriber: ") + error.what());
      }
    });

    // The table.
    std::printf("%7s %8s %7s %5s %7s %9s %9s %9s %8s %7s %9s %8s\n", "t_s", "rss_MiB", "threads", "fds",
                "cpu_%", "stat_p50", "stat_p99", "goto_ms", "goals", "events", "recog_p50", "frames");
    std::vector<soak::TimedValue> rss;
    const double duration_s = minutes * 60;
    ProcessSample previous = SampleProcess(daemon);
    double previous_t = 0;
    size_t status_seen = 0, goto_seen = 0;
    int first_fds = -1, max_first_fds = 0;
    ProcessSample last;
    for (int row = 1;; ++row) {
      const double target_s = std::min(duration_s, row * sample_s);
      while (now_s() < target_s) std::this_thread::sleep_for(milliseconds(100));
      last = SampleProcess(daemon);
      const double t = now_s();
      if (!last.alive) {
        m.Error("the daemon is gone");
        break;
      }
      rss.push_back({t, last.rss_mib});
      if (t <= duration_s / 5) {
        if (first_fds < 0) first_fds = last.open_files;
        max_first_fds = std::max(max_first_fds, last.open_files);
      }
      std::vector<double> window, goto_window;
      std::lock_guard lock(m.mutex);
      for (; status_seen < m.status_ms.size(); ++status_seen)
        window.push_back(m.status_ms[status_seen].value);
      for (; goto_seen < m.goto_reply_ms.size(); ++goto_seen)
        goto_window.push_back(m.goto_reply_ms[goto_seen].value);
      const double cpu_percent = 100 * (last.cpu_s - previous.cpu_s) / std::max(1e-3, t - previous_t);
      char goals_text[32];
      std::snprintf(goals_text, sizeof(goals_text), "%d/%d/%d", m.gotos_succeeded, m.gotos_failed,
                    m.gotos_timed_out);
      std::printf("%7.0f %8.1f %7d %5d %7.0f %9.2f %9.2f %9.2f %8s %7d %9.1f %8lld\n", t, last.rss_mib,
                  last.threads, last.open_files, cpu_percent, robotd::Percentile(window, 0.5),
                  robotd::Percentile(window, 0.99), goto_window.empty() ? NAN : robotd::Median(goto_window),
                  goals_text, m.events, m.recognition_p50_ms, static_cast<long long>(m.frames_processed));
      std::fflush(stdout);
      previous = last;
      previous_t = t;
      if (t >= duration_s) break;
    }
    stop = true;
    goals.join();
    poller.join();
    subscriber.join();

    // The daemon ends cleanly.
    control.reset();
    ::kill(daemon, SIGTERM);
    int wait_status = 0;
    ::waitpid(daemon, &wait_status, 0);

    std::vector<soak::TimedValue> status_ms;
    {
      std::lock_guard lock(m.mutex);
      status_ms = m.status_ms;
    }
    soak::SoakVerdict verdict = soak::JudgeSoak(rss, status_ms, duration_s, bounds);
    if (!WIFEXITED(wait_status) || WEXITSTATUS(wait_status) != 0) {
      verdict.problems.push_back("the daemon did not exit cleanly on SIGTERM (status " +
                                 std::to_string(wait_status) + ")");
    }
    for (const std::string& error : m.errors) verdict.problems.push_back(error);
    // A goto takes about a minute: a shorter run (the CI one) may see none end after the warm-up's.
    if (m.gotos_succeeded + m.gotos_failed == 0 && duration_s >= goal_timeout_s) {
      verdict.problems.push_back("no goto finished");
    }
    if (m.unhealthy > 0)
      verdict.problems.push_back(std::to_string(m.unhealthy) + " status replies said unhealthy");
    if (last.open_files > max_first_fds + 16) {
      verdict.problems.push_back("open files grow: " + std::to_string(first_fds) + " at the start, " +
                                 std::to_string(last.open_files) + " at the end");
    }
    std::printf(
        "\nRSS after the warm-up fifth %.1f -> %.1f MiB (max %.1f), slope %+.2f MiB per 10 min (bound %.1f)\n"
        "status latency first fifth p50 %.2f ms p99 %.2f ms (%zu), last fifth p50 %.2f ms p99 %.2f ms (%zu); "
        "bound %.1fx + %.0f ms\n"
        "gotos %d succeeded, %d failed, %d over the goal timeout; %d events (%d detections), %lld frames "
        "recognized; "
        "warm-up %.0f s\n",
        verdict.rss_first_mib, verdict.rss_last_mib, verdict.rss_max_mib, verdict.rss_slope_mib_per_10min,
        bounds.max_rss_slope_mib_per_10min, verdict.first_fifth.p50_ms, verdict.first_fifth.p99_ms,
        verdict.first_fifth.samples, verdict.last_fifth.p50_ms, verdict.last_fifth.p99_ms,
        verdict.last_fifth.samples, bounds.max_latency_ratio, bounds.latency_slack_ms, m.gotos_succeeded,
        m.gotos_failed, m.gotos_timed_out, m.events, m.detections, static_cast<long long>(m.frames_processed),
        warm_up_s);
    if (verdict.flat()) {
      std::printf("verdict: flat\n");
    } else {
      std::printf("verdict: NOT flat\n");
      for (const std::string& problem : verdict.problems) std::printf("  - %s\n", problem.c_str());
      std::printf("daemon log: %s\n", log.c_str());
    }
    if (keep_dir.empty() && verdict.flat()) fs::remove_all(dir);
    return verdict.flat() ? 0 : 1;
  });
}
