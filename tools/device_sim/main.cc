// robotd-device-sim ptu|p2os [options]
//
// Creates a pseudo-terminal, prints the path a driver should open as the first line on stdout,
// and serves the byte-level simulator on it until SIGINT/SIGTERM. Faults are injected by lines
// on stdin (a closed stdin is fine: the simulator keeps serving):
//   ptu:  garbage N | drop N | silent on|off | unplug | plug | limit P|T | refuse MESSAGE
//   p2os: garbage N | corrupt N | silent on|off | deaf on|off | unplug | plug | stall L R | bumpers FRONT
//   REAR |
//         battery VOLTS (watchdog wake-ups are logged on stderr; one that resumed an old setpoint as a
//         warning)
//   both: status
// Example: robotd-device-sim ptu --link /tmp/ptu  then in robotd.toml: [ptu] driver = "ptu46", port =
// "/tmp/ptu"
#include <poll.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <atomic>
#include <csignal>
#include <cstdio>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>

#include "core/logging.h"
#include "core/tool_main.h"
#include "drivers/p2os/p2os_simulator.h"
#include "drivers/ptu46/ptu46_simulator.h"

namespace {

std::atomic<bool> g_stop{false};
void OnSignal(int) { g_stop = true; }

// Reads stdin lines without blocking the shutdown; returns false once stdin is closed.
bool NextCommand(bool& stdin_open, std::string& line) {
  if (!stdin_open) {
    ::usleep(100000);
    return false;
  }
  pollfd entry{STDIN_FILENO, POLLIN, 0};
  if (::poll(&entry, 1, 100) <= 0) return false;
  if (!std::getline(std::cin, line)) {
    stdin_open = false;
    return false;
  }
  return true;
}

void Reply(const std::string& text) { std::cout << text << std::endl; }

}  // namespace

int main(int argc, char** argv) {
  using namespace robotd;
  using namespace robotd::drivers;
  CLI::App app{"Simulated PTU-46 or Pioneer P2OS robot on a pseudo-terminal"};
  app.require_subcommand(1);
  std::string link;
  bool verbose = false;
  app.add_option("--link", link, "stable path for the pty (a symlink, re-pointed after unplug/plug)");
  app.add_flag("-v,--verbose", verbose, "log at debug level");

  CLI::App* ptu = app.add_subcommand("ptu", "Directed Perception PTU-46 (ASCII protocol)")->fallthrough();
  std::string line_end = "crlf";
  double reset_s = 20, resolution = 185.1428;
  bool terse_at_start = false;
  ptu->add_option("--line-end", line_end, "line end of replies: cr, lf or crlf")
      ->check(CLI::IsMember({"cr", "lf", "crlf"}));
  ptu->add_option("--reset-seconds", reset_s, "duration of the reset (R) sequence")
      ->check(CLI::Range(0.0, 300.0));
  ptu->add_option("--resolution", resolution, "arc-seconds per position (PR/TR)")
      ->check(CLI::Range(1.0, 1000.0));
  ptu->add_flag("--terse", terse_at_start, "start in terse mode with echo off");

  CLI::App* p2os = app.add_subcommand("p2os", "Pioneer 2-AT running P2OS/ARCOS")->fallthrough();
  std::string subclass = "p2at8+";
  double watchdog_s = 2;
  int sonars = 0;
  bool arcos = false;
  p2os->add_option("--subclass", subclass, "subclass reported in SYNC2")
      ->check(CLI::IsMember({"p2at", "p2at8", "p2at8+"}));
  p2os->add_option("--watchdog", watchdog_s, "seconds without a client packet before the robot stops")
      ->check(CLI::Range(0.1, 60.0));
  p2os->add_option("--sonars", sonars, "sonar readings per SIP")->check(CLI::Range(0, 16));
  p2os->add_flag("--arcos", arcos, "append the newer ARCOS SIP fields");
  CLI11_PARSE(app, argc, argv);

  ConfigureLogging(LogTarget::kStderr, verbose ? spdlog::level::debug : spdlog::level::info);
  std::signal(SIGINT, OnSignal);
  std::signal(SIGTERM, OnSignal);
  std::signal(SIGPIPE, SIG_IGN);
  auto clock = MakeSteadyClock();

  return robotd::RunTool("robotd-device-sim", [&] {
    std::unique_ptr<ptu46::Ptu46Simulator> ptu_sim;
    std::unique_ptr<p2os::P2osSimulator> p2os_sim;
    if (ptu->parsed()) {
      ptu46::Ptu46SimulatorOptions options;
      options.link_path = link;
      options.line_end = line_end == "cr" ? "\r" : line_end == "lf" ? "\n" : "\r\n";
      options.unit.reset_duration = Seconds(reset_s);
      options.unit.pan.resolution_arcsec = options.unit.tilt.resolution_arcsec = resolution;
      options.unit.echo = options.unit.verbose = !terse_at_start;
      ptu_sim = std::make_unique<ptu46::Ptu46Simulator>(options, clock);
      Reply(ptu_sim->Path());
    } else {
      p2os::P2osSimulatorOptions options;
      options.link_path = link;
      options.robot.subclass = subclass;
      options.robot.watchdog = Seconds(watchdog_s);
      options.robot.sonar_count = sonars;
      options.robot.arcos_fields = arcos;
      p2os_sim = std::make_unique<p2os::P2osSimulator>(options, clock);
      Reply(p2os_sim->Path());
    }
    bool stdin_open = true;
    std::string line;
    while (!g_stop) {
      if (!NextCommand(stdin_open, line)) continue;
      std::istringstream in(line);
      std::string word;
      in >> word;
      if (word.empty()) continue;
      if (word == "unplug") {
        ptu_sim ? ptu_sim->Unplug() : p2os_sim->Unplug();
      } else if (word == "plug") {
        ptu_sim ? ptu_sim->Plug() : p2os_sim->Plug();
        Reply(ptu_sim ? ptu_sim->Path() : p2os_sim->Path());
        continue;
      } else if (word == "silent") {
        std::string state;
        in >> state;
        ptu_sim ? ptu_sim->SetSilent(state != "off") : p2os_sim->SetSilent(state != "off");
      } else if (word == "garbage") {
        size_t n = 32;
        in >> n;
        ptu_sim ? ptu_sim->InjectGarbage(n) : p2os_sim->InjectGarbage(n);
      } else if (ptu_sim && word == "drop") {
        int n = 1;
        in >> n;
        ptu_sim->DropReplies(n);
      } else if (ptu_sim && word == "limit") {
        std::string axis;
        in >> axis;
        ptu_sim->EmitLimitHit(axis == "T" || axis == "t" ? ptu46::Axis::kTilt : ptu46::Axis::kPan);
      } else if (ptu_sim && word == "refuse") {
        std::string message;
        std::getline(in >> std::ws, message);
        ptu_sim->RefuseNext(message.empty() ? "Axis Error" : message);
      } else if (ptu_sim && word == "status") {
        Reply("pan " + std::to_string(ptu_sim->Position(ptu46::Axis::kPan)) + " tilt " +
              std::to_string(ptu_sim->Position(ptu46::Axis::kTilt)) + " (positions)");
        continue;
      } else if (p2os_sim && word == "deaf") {
        std::string state;
        in >> state;
        p2os_sim->SetDeaf(state != "off");
      } else if (p2os_sim && word == "corrupt") {
        int n = 1;
        in >> n;
        p2os_sim->CorruptNext(n);
      } else if (p2os_sim && word == "stall") {
        int left = 0, right = 0;
        in >> left >> right;
        p2os_sim->SetStall(left != 0, right != 0);
      } else if (p2os_sim && word == "bumpers") {
        int front = 0, rear = 0;
        in >> front >> rear;
        p2os_sim->SetBumpers(static_cast<uint8_t>(front), static_cast<uint8_t>(rear));
      } else if (p2os_sim && word == "battery") {
        double volts = 12.6;
        in >> volts;
        p2os_sim->SetBattery(volts);
      } else if (p2os_sim && word == "status") {
        const Pose2D pose = p2os_sim->PoseMm();
        const auto wakes = p2os_sim->WatchdogWakes();
        const auto resumed =
            std::count_if(wakes.begin(), wakes.end(), [](const auto& w) { return w.resumed; });
        char text[200];
        std::snprintf(
            text, sizeof text,
            "x %.0f mm y %.0f mm theta %.1f deg v %.0f mm/s motors %s watchdog %s wakes %zu resumed %ld",
            pose.x_m, pose.y_m, pose.theta_rad * 180 / 3.141592653589793, p2os_sim->VelocityMmPerS(),
            p2os_sim->MotorsEnabled() ? "on" : "off", p2os_sim->WatchdogTripped() ? "tripped" : "ok",
            wakes.size(), static_cast<long>(resumed));
        Reply(text);
        continue;
      } else {
        Reply("unknown command: " + line);
        continue;
      }
      Reply("ok");
    }
  });
}
