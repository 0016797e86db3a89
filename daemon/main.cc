// robotd: the robot's vision and navigation daemon. See README.md and docs/.
#include <signal.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <iostream>
#include <optional>

#include "core/clock.h"
#include "core/config_reader.h"
#include "core/heap_settings.h"
#include "core/logging.h"
#include "daemon/daemon.h"
#include "daemon/file_access.h"
#include "daemon/systemd_notify.h"

namespace {

constexpr const char* kDefaultConfig = "/etc/robotd/robotd.toml";

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"robotd: vision-based navigation and object recognition daemon"};
  std::string config_path = kDefaultConfig;
  std::string socket, data_dir, log_level, log_target = "auto";
  bool check_only = false;
  app.add_option("-c,--config", config_path, "configuration file (TOML)")->capture_default_str();
  app.add_option("--socket", socket, "Unix socket path (overrides daemon.socket)");
  app.add_option("--data-dir", data_dir, "data directory (overrides daemon.data_dir)");
  app.add_option("--log-level", log_level, robotd::LogLevelList("|") + " (overrides daemon.log_level)");
  app.add_option("--log-target", log_target, "auto|stderr|journal")
      ->check(CLI::IsMember({"auto", "stderr", "journal"}));
  app.add_flag("--check-config", check_only, "validate the configuration and exit");
  app.set_version_flag("--version", robotd::Version());
  CLI11_PARSE(app, argc, argv);

  // Signals are taken synchronously by this thread only; every other thread inherits the mask.
  // Blocked before anything else runs: loading the configuration builds the drivers and the
  // simulated world, and a thread started there (OpenCV's pool resizing a texture) with the
  // signals open would take a SIGTERM by its default action and kill the process (status 143,
  // seen once in ~15 load-test runs) instead of a clean shutdown.
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGTERM);
  sigaddset(&signals, SIGINT);
  sigaddset(&signals, SIGHUP);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);
  signal(SIGPIPE, SIG_IGN);

  robotd::KeepImageBuffersInHeap();
  robotd::LimitDecodedImagePixels();  // before anything is decoded (world textures, client images)

  robotd::ConfigOverrides overrides;
  if (!socket.empty()) overrides.socket_path = socket;
  if (!data_dir.empty()) overrides.data_dir = data_dir;
  if (!log_level.empty()) overrides.log_level = log_level;

  const robotd::LogTarget target = log_target == "journal"  ? robotd::LogTarget::kJournal
                                   : log_target == "stderr" ? robotd::LogTarget::kStderr
                                                            : robotd::LogTarget::kAuto;
  robotd::ConfigureLogging(target, spdlog::level::info);

  std::optional<robotd::LoadedConfig> loaded;
  try {
    loaded = robotd::LoadConfig(config_path, overrides);
  } catch (const std::exception& error) {
    // Printed plainly as well as logged: this is what a user sees when start-up fails.
    std::cerr << "robotd: configuration error: " << error.what() << "\n";
    return 2;
  }
  if (!check_only) robotd::SetLogLevel(*robotd::ParseLogLevel(loaded->config.log_level));

  auto log = robotd::Logger("daemon");
  std::optional<robotd::Daemon> constructed;
  try {
    // Settings that need the daemon's parts to be checked (daemon.allowed_commands names commands).
    // Building the daemon opens no device, socket or file (Start does), so --check-config does it too.
    constructed.emplace(std::move(*loaded), overrides);
  } catch (const std::exception& error) {
    std::cerr << "robotd: configuration error: " << error.what() << "\n";
    if (!check_only) log->critical("configuration error: {}", error.what());
    return 2;
  }
  if (check_only) {
    std::cout << config_path << ": OK\n";
    return 0;
  }
  robotd::Daemon& daemon = *constructed;
  try {
    daemon.Start();
  } catch (const std::exception& error) {
    std::cerr << "robotd: cannot start: " << error.what() << "\n";
    log->critical("cannot start: {}", error.what());
    daemon.Stop();
    return 1;
  }
  robotd::NotifyReady("serving");

  const timespec tick{0, 50'000'000};  // 50 ms: watchdog, stats and stop requests
  for (;;) {
    const int signal_number = sigtimedwait(&signals, nullptr, &tick);
    if (signal_number == SIGTERM || signal_number == SIGINT) {
      log->info("{} received, shutting down", signal_number == SIGTERM ? "SIGTERM" : "SIGINT");
      break;
    }
    if (signal_number == SIGHUP) daemon.Reload();
    if (daemon.stop_requested()) break;
    daemon.Tick();
  }
  const auto stopping = std::chrono::steady_clock::now();
  robotd::NotifyStopping();
  daemon.Stop();
  log->info("shutdown took {:.0f} ms", robotd::MillisecondsSince(stopping));
  robotd::FlushLogs();
  return 0;
}
