#pragma once
// The robotd process: owns the drivers, every thread (server, camera feed, scheduler, navigator) and all
// shared state, and wires the commands of the protocol to them.
#include <atomic>
#include <chrono>
#include <functional>
#include <initializer_list>
#include <memory>
#include <mutex>

#include "core/version.h"
#include "daemon/camera_feed.h"
#include "daemon/command_registry.h"
#include "daemon/daemon_config.h"
#include "daemon/dashboard_server.h"
#include "daemon/device_commands.h"
#include "daemon/device_ownership.h"
#include "daemon/event_hub.h"
#include "daemon/localization_service.h"
#include "daemon/map_store.h"
#include "daemon/navigation_commands.h"
#include "daemon/navigator.h"
#include "daemon/recognition_commands.h"
#include "daemon/recognition_model_store.h"
#include "daemon/scheduler.h"
#include "daemon/server.h"

namespace robotd {

class Daemon {
 public:
  Daemon(LoadedConfig loaded, ConfigOverrides overrides);
  ~Daemon();
  Daemon(const Daemon&) = delete;
  Daemon& operator=(const Daemon&) = delete;

  // Binds the socket (throws ServerError), opens the drivers (a failing device is reported and
  // retried, not fatal) and starts the threads.
  void Start();
  // Stops threads and devices in the order Daemon::Stop states (motion ends before anything
  // else winds down). Idempotent.
  void Stop();
  // Thread-safe; Run loops (main.cc) poll stop_requested().
  void RequestStop() { stop_requested_.store(true); }
  bool stop_requested() const { return stop_requested_.load(); }
  // SIGHUP: re-reads the configuration file; applies what can change live (log level) and names
  // the keys that need a restart. A broken file is reported and the running configuration kept.
  void Reload();
  // Called periodically by the main loop: feeds the systemd watchdog while every loop makes
  // progress, and publishes the "stats" stream.
  void Tick();
  // True when every thread beat within `max_age_s`.
  bool Healthy(double max_age_s) const;
  nlohmann::json Status() const;

 private:
  void RegisterCommands();
  // Throws naming the file and the reason when a file the configuration requires does not load.
  void CheckRequiredFiles();
  // Runs `action` on each configured device, in `order` ("camera", "pan-tilt", "base",
  // "heading"); a failure is logged (as "failed to <failed>") and the others go on.
  void EachDevice(std::initializer_list<const char*> order, const char* failed,
                  const std::function<void(drivers::Device&)>& action);
  void OpenDrivers();
  void StopBase();
  void CloseDrivers();
  nlohmann::json StatsJson() const;
  nlohmann::json DriversJson() const;
  nlohmann::json NavigatorJson() const;
  nlohmann::json DashboardJson() const;

  DaemonConfig config_;
  mutable std::mutex log_level_mutex_;  // config_.log_level: written on SIGHUP, read by `status`
  ConfigOverrides overrides_;
  drivers::DriverSet drivers_;
  EventHub events_;
  DeviceOwnership ownership_;
  std::unique_ptr<DeviceCommands> device_commands_;
  CommandRegistry commands_;
  std::unique_ptr<Server> server_;
  std::unique_ptr<CameraFeed> camera_feed_;
  std::unique_ptr<FileAccess> files_;
  std::unique_ptr<RecognitionModelStore> models_;
  std::unique_ptr<RecognitionCommands> recognition_;
  std::unique_ptr<Scheduler> scheduler_;
  MapStore map_;
  std::unique_ptr<LocalizationService> localization_;
  std::unique_ptr<Navigator> navigator_;
  std::unique_ptr<NavigationCommands> navigation_commands_;
  std::unique_ptr<DashboardServer> dashboard_;  // null unless [dashboard] listen is set
  std::string dashboard_error_;                 // why it could not listen (set in Start only)
  std::chrono::steady_clock::time_point started_;
  std::chrono::steady_clock::time_point last_stats_;
  std::chrono::steady_clock::time_point last_watchdog_;
  std::optional<std::chrono::microseconds> watchdog_interval_;
  std::atomic<bool> stop_requested_{false};
  bool running_ = false;
};

}  // namespace robotd
