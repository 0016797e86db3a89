// robotctl: the command-line client of robotd. Human-readable output by default, --json for
// scripts. Exit status: 0 success, 1 the daemon refused or the goal failed, 2 usage error,
// 3 the daemon could not be reached.
#include <cmath>
#include <cstdlib>
#include <thread>
#include <iostream>

#include <CLI/CLI.hpp>

#include "daemon/client.h"
#include "daemon/runtime_paths.h"
#include "tools/robotctl/navigation_cli.h"
#include "tools/robotctl/output.h"
#include "tools/robotctl/recognition_cli.h"
#include "tools/robotctl/status_text.h"

namespace {

using nlohmann::json;
using std::chrono::milliseconds;

using robotctl::kRefused;
using robotctl::kUnreachable;
using robotctl::Options;
using robotctl::Report;
using robotctl::Timeout;
using robotctl::WaitForGoal;

std::filesystem::path SocketPath(const Options& options) {
  if (!options.socket.empty()) return options.socket;
  if (const char* env = std::getenv("ROBOTD_SOCKET"); env != nullptr && env[0] != '\0') return env;
  return robotd::DefaultSocketPath();
}

// Polls ptu.await until the driver reports the move completed and settled (or 30 s pass): a
// reading near the target is not enough, the unit may still be moving or ringing.
int WaitForPtu(robotd::Client& client, const Options& options) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  while (std::chrono::steady_clock::now() < deadline) {
    const json reply = client.Call("ptu.await", {{"timeout_s", 0.1}}, Timeout(options.timeout_s));
    if (!reply.value("ok", false)) return Report(reply, options, robotctl::PtuText);
    if (reply["result"].value("completed", false)) {
      if (!options.json_output) std::cout << "reached\n";
      return 0;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  std::cerr << "robotctl: the pan-tilt unit did not reach its target within 30 s\n";
  return kRefused;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"robotctl: control and watch robotd"};
  app.require_subcommand(1);
  Options options;
  app.add_option("--socket", options.socket, "daemon socket (default: $ROBOTD_SOCKET, else the daemon's default)");
  app.add_flag("--json", options.json_output, "print the daemon's JSON replies and events, one per line");
  app.add_option("--timeout", options.timeout_s, "seconds to wait for a reply")->capture_default_str();

  auto* status = app.add_subcommand("status", "show the daemon's state");
  auto* commands = app.add_subcommand("commands", "list the daemon's commands");

  auto* go = app.add_subcommand("goto", "drive to a map node");
  std::string node;
  bool wait = false;
  double wait_s = 1800;
  go->add_option("node", node, "destination node")->required();
  go->add_flag("--wait", wait, "follow the goal's progress until it ends (exit 1 unless it succeeds)");
  go->add_option("--wait-timeout", wait_s, "seconds --wait waits at most")->capture_default_str();

  auto* cancel = app.add_subcommand("cancel", "cancel a goal");
  uint64_t goal_id = 0;
  cancel->add_option("goal_id", goal_id, "id printed by goto")->required();

  auto* watch = app.add_subcommand("watch", "print events of streams (stats, nav, detections) until interrupted");
  std::vector<std::string> streams;
  int64_t count = -1;
  double duration_s = -1;
  watch->add_option("streams", streams, "streams to watch")->required();
  watch->add_option("--count", count, "stop after this many events");
  watch->add_option("--duration", duration_s, "stop after this many seconds");

  auto* shutdown = app.add_subcommand("shutdown", "stop the daemon (if its configuration allows)");

  auto* call = app.add_subcommand("call", "send any command with JSON arguments");
  std::string call_cmd, call_args = "{}";
  call->add_option("cmd", call_cmd, "command name")->required();
  call->add_option("args", call_args, "arguments as a JSON object");

  auto* ptu = app.add_subcommand("ptu", "manual pan-tilt control (refused while the navigator owns the unit)");
  ptu->require_subcommand(1);
  auto* ptu_status = ptu->add_subcommand("status", "position, limits and health");
  auto* ptu_move = ptu->add_subcommand("move", "move to absolute angles in degrees");
  std::optional<double> pan_deg, tilt_deg;
  bool ptu_wait = false;
  ptu_move->add_option("--pan", pan_deg, "pan in degrees, left positive");
  ptu_move->add_option("--tilt", tilt_deg, "tilt in degrees, up positive");
  ptu_move->add_flag("--wait", ptu_wait, "wait until the unit reaches the target");
  auto* ptu_halt = ptu->add_subcommand("halt", "stop where it is");

  auto* base = app.add_subcommand("base", "manual base control");
  base->require_subcommand(1);
  auto* base_status = base->add_subcommand("status", "odometry, speeds, stall, battery and health");
  auto* base_drive = base->add_subcommand("drive", "drive for a while, then stop (refused while the navigator owns the base)");
  double linear_mps = 0, angular_dps = 0, drive_s = 1;
  base_drive->add_option("--linear", linear_mps, "forward speed, m/s");
  base_drive->add_option("--angular", angular_dps, "turn rate, deg/s, counter-clockwise positive");
  base_drive->add_option("--duration", drive_s, "seconds before the base stops by itself (max 10)")->capture_default_str();
  auto* base_stop = base->add_subcommand("stop", "stop now (always allowed)");

  robotctl::NavigationCli navigation;
  navigation.Add(app);
  robotctl::RecognitionCli recognition;
  recognition.Add(app);

  CLI11_PARSE(app, argc, argv);

  try {
    robotd::Client client(SocketPath(options));
    const milliseconds timeout = Timeout(options.timeout_s);
    if (std::optional<int> rc = navigation.Run(client, options)) return *rc;
    if (std::optional<int> rc = recognition.Run(client, options)) return *rc;
    if (*status) return Report(client.Call("status", json::object(), timeout), options, robotctl::StatusText);
    if (*commands) {
      return Report(client.Call("help", json::object(), timeout), options, [](const json& list) {
        std::string text;
        for (const json& command : list) {
          // What the daemon says of access (docs/security.md): read-only commands, and those its
          // allow list refuses.
          std::string marks;
          if (command.value("access", "") == "read") marks += " [read-only]";
          if (!command.value("allowed", true)) marks += " [not allowed here]";
          text += command.value("cmd", "") + marks + "  " + command.value("help", "") + "\n";
          for (const json& arg : command["args"]) {
            text += "    " + arg.value("name", "") + " (" + arg.value("type", "") +
                    (arg.value("required", false) ? ", required" : "") + "): " + arg.value("help", "") + "\n";
          }
        }
        return text;
      });
    }
    if (*go) {
      const json reply = client.Call("goto", {{"node", node}}, timeout);
      const int rc = Report(reply, options, [](const json& result) {
        return "goal " + std::to_string(result.value("goal_id", 0)) + " to \"" + result.value("node", "") + "\" accepted";
      });
      if (rc != 0 || !wait) return rc;
      return WaitForGoal(client, reply["result"]["goal_id"].get<uint64_t>(), options, wait_s,
                         robotctl::GotoResultText);
    }
    if (*cancel) {
      return Report(client.Call("cancel", {{"goal_id", goal_id}}, timeout), options, [](const json& result) {
        return "cancel of goal " + std::to_string(result.value("goal_id", 0)) + " requested";
      });
    }
    if (*watch) {
      const int rc = Report(client.Call("subscribe", {{"streams", streams}}, timeout), options,
                            [](const json&) { return std::string(); });
      if (rc != 0) return rc;
      const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(duration_s);
      for (int64_t seen = 0; count < 0 || seen < count;) {
        if (duration_s >= 0 && std::chrono::steady_clock::now() >= deadline) break;
        auto message = client.NextMessage(milliseconds(200));
        if (!message || !message->contains("event")) continue;
        std::cout << (options.json_output ? message->dump() : robotctl::EventText(*message)) << std::endl;
        ++seen;
      }
      return 0;
    }
    if (*shutdown) {
      return Report(client.Call("shutdown", json::object(), timeout), options,
                    [](const json&) { return std::string("robotd is shutting down"); });
    }
    if (*ptu_status) return Report(client.Call("ptu.status", json::object(), timeout), options, robotctl::PtuText);
    if (*ptu_move) {
      json args = json::object();
      if (pan_deg) args["pan_deg"] = *pan_deg;
      if (tilt_deg) args["tilt_deg"] = *tilt_deg;
      const json reply = client.Call("ptu.move", args, timeout);
      const int rc = Report(reply, options, [](const json& result) {
        return "moving to pan " + result["target"]["pan_deg"].dump() + " deg, tilt " + result["target"]["tilt_deg"].dump() +
               " deg";
      });
      if (rc != 0 || !ptu_wait) return rc;
      return WaitForPtu(client, options);
    }
    if (*ptu_halt) return Report(client.Call("ptu.halt", json::object(), timeout), options, [](const json&) { return std::string("halted"); });
    if (*base_status) return Report(client.Call("base.status", json::object(), timeout), options, robotctl::BaseText);
    if (*base_drive) {
      return Report(client.Call("base.drive", {{"linear_mps", linear_mps}, {"angular_dps", angular_dps}, {"duration_s", drive_s}},
                                timeout),
                    options, [](const json& r) {
                      return "driving at " + r["linear_mps"].dump() + " m/s, " + r["angular_dps"].dump() + " deg/s for " +
                             r["duration_s"].dump() + " s";
                    });
    }
    if (*base_stop) return Report(client.Call("base.stop", json::object(), timeout), options, [](const json&) { return std::string("stopped"); });
    if (*call) {
      json args = json::parse(call_args, nullptr, false);
      if (args.is_discarded() || !args.is_object()) {
        std::cerr << "robotctl: call: arguments must be a JSON object, got: " << call_args << "\n";
        return 2;
      }
      return Report(client.Call(call_cmd, args, timeout), options, [](const json& result) { return result.dump(2); });
    }
  } catch (const robotd::ClientError& error) {
    std::cerr << "robotctl: " << error.what() << "\n";
    return kUnreachable;
  }
  return 2;
}
