#include "daemon/daemon.h"

#include <unistd.h>

#include <algorithm>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "core/logging.h"
#include "daemon/systemd_notify.h"

namespace robotd {

using protocol::Json;

namespace {

// The navigator's refusals in the protocol's words.
protocol::CommandError ToCommandError(const GoalError& error) {
  return protocol::CommandError(
      error.reason() == GoalError::Reason::kBusy ? protocol::kBusy : protocol::kNotFound, error.what());
}

Json HealthJson(const drivers::DeviceHealth& health) {
  return {{"connected", health.connected}, {"last_error", health.last_error}, {"errors", health.errors},
          {"reconnects", health.reconnects}};
}

Json DeviceJson(const drivers::Device* device) {
  if (!device) return {{"driver", "none"}};
  Json json = HealthJson(device->Health());
  json["driver"] = device->Kind();
  return json;
}

Json HeartbeatJson(const Heartbeat& heartbeat) {
  return {{"running", heartbeat.running()}, {"seconds_since_progress", heartbeat.SecondsSinceBeat()}};
}

}  // namespace

Daemon::Daemon(LoadedConfig loaded, ConfigOverrides overrides)
    : config_(std::move(loaded.config)), overrides_(std::move(overrides)), drivers_(std::move(loaded.drivers)) {
  server_ = std::make_unique<Server>(config_.server, commands_, events_);
  // The per-frame work until the recognizers exist: the cheap attributes the selector will use.
  scheduler_ = std::make_unique<Scheduler>(config_.scheduler, *drivers_.camera, drivers_.clock,
                                           [](const drivers::Frame& frame) {
                                             cv::Scalar mean, stddev;
                                             cv::meanStdDev(frame.image, mean, stddev);
                                           });
  navigator_ = std::make_unique<Navigator>(NavigatorOptions{config_.data_dir / "map.rbtmap"}, events_, ownership_);
  device_commands_ = std::make_unique<DeviceCommands>(drivers_, ownership_);
  RegisterCommands();
}

Daemon::~Daemon() { Stop(); }

void Daemon::Start() {
  started_ = std::chrono::steady_clock::now();
  last_stats_ = last_watchdog_ = started_;
  watchdog_interval_ = WatchdogInterval();
  std::error_code ec;
  std::filesystem::create_directories(config_.data_dir, ec);
  if (ec) Logger("daemon")->warn("cannot create data directory {}: {}", config_.data_dir.string(), ec.message());
  server_->Bind();
  OpenDrivers();
  running_ = true;
  scheduler_->Start();
  navigator_->Start();
  server_->Start();
  Logger("daemon")->info("robotd {} started (config {}, data {})", Version(), config_.config_path.string(),
                         config_.data_dir.string());
}

void Daemon::Stop() {
  if (!running_) return;
  running_ = false;
  // The shutdown order, stated here only: first what commands motion (the navigator's goal, its
  // cancellation takes effect within 0.3 s), then the frame work (recognition), then the base is
  // stopped (a robot must not keep driving while the rest winds down), then the socket (whose
  // clients could command the base until now: it is stopped again if they did), then the devices.
  navigator_->Stop();
  scheduler_->Stop();
  StopBase();
  server_->Stop();
  StopBase();
  CloseDrivers();
  Logger("daemon")->info("stopped");
}

void Daemon::StopBase() {
  if (!drivers_.base) return;
  try {
    drivers_.base->Stop();
  } catch (const std::exception& error) {
    Logger("daemon")->error("stopping the base failed: {}", error.what());
  }
}

void Daemon::EachDevice(std::initializer_list<const char*> order, const char* failed,
                        const std::function<void(drivers::Device&)>& action) {
  const std::pair<const char*, drivers::Device*> devices[] = {{"camera", drivers_.camera.get()},
                                                              {"pan-tilt", drivers_.pan_tilt.get()},
                                                              {"base", drivers_.base.get()},
                                                              {"heading", drivers_.heading.get()}};
  for (const char* name : order) {
    for (const auto& [what, device] : devices) {
      if (std::string_view(what) != name || device == nullptr) continue;
      try {
        action(*device);
      } catch (const std::exception& error) {
        // Not fatal: status reports it, and a driver that can reconnect keeps trying.
        Logger("daemon")->error("{} ({}) failed to {}: {}", what, device->Kind(), failed, error.what());
      }
    }
  }
}

void Daemon::OpenDrivers() {
  EachDevice({"camera", "pan-tilt", "base", "heading"}, "open",
             [](drivers::Device& device) { device.Open(); });
}

void Daemon::CloseDrivers() {
  EachDevice({"base", "pan-tilt", "heading", "camera"}, "close",
             [](drivers::Device& device) { device.Close(); });
}

bool Daemon::Healthy(double max_age_s) const {
  for (const Heartbeat* heartbeat : {&server_->heartbeat(), &scheduler_->heartbeat(), &navigator_->heartbeat()}) {
    if (!heartbeat->running() || heartbeat->SecondsSinceBeat() > max_age_s) return false;
  }
  return true;
}

void Daemon::Tick() {
  const auto now = std::chrono::steady_clock::now();
  if (watchdog_interval_ && now - last_watchdog_ >= *watchdog_interval_ / 4) {
    // Fed only while every loop makes progress: a hung thread lets systemd restart us.
    if (Healthy(2.0)) {
      NotifyWatchdog();
      last_watchdog_ = now;
    } else {
      Logger("daemon")->warn("a loop made no progress for 2 s; withholding the watchdog");
    }
  }
  device_commands_->Tick();
  if (now - last_stats_ >= std::chrono::duration<double>(config_.stats_period_s)) {
    last_stats_ = now;
    events_.Publish(protocol::kStatsStream, StatsJson());
  }
}

void Daemon::Reload() {
  auto log = Logger("daemon");
  try {
    DaemonConfig fresh = CheckConfig(config_.config_path, overrides_);
    std::vector<std::string> restart_keys;
    for (const std::string& key : ChangedKeys(config_.flattened, fresh.flattened)) {
      if (key != "daemon.log_level") restart_keys.push_back(key);
    }
    if (fresh.log_level != [this] {
          std::lock_guard lock(log_level_mutex_);
          return config_.log_level;
        }()) {
      SetLogLevel(*ParseLogLevel(fresh.log_level));
      log->info("log level is now {}", fresh.log_level);
      std::lock_guard lock(log_level_mutex_);
      config_.log_level = fresh.log_level;
    }
    config_.flattened["daemon.log_level"] = fresh.flattened["daemon.log_level"];
    if (!restart_keys.empty()) {
      std::string list;
      for (const auto& key : restart_keys) list += (list.empty() ? "" : ", ") + key;
      log->warn("reload: {} changed; these take effect after a restart", list);
    } else {
      log->info("configuration reloaded");
    }
  } catch (const std::exception& error) {
    log->error("reload failed, keeping the running configuration: {}", error.what());
  }
}

Json Daemon::DriversJson() const {
  Json camera = DeviceJson(drivers_.camera.get());
  const drivers::CameraInfo info = drivers_.camera->Info();
  camera["width_px"] = info.width_px;
  camera["height_px"] = info.height_px;
  camera["rate_hz"] = info.rate_hz;
  return {{"camera", camera},
          {"ptu", DeviceJson(drivers_.pan_tilt.get())},
          {"base", DeviceJson(drivers_.base.get())},
          {"heading", DeviceJson(drivers_.heading.get())}};
}

Json Daemon::StatsJson() const {
  return {{"scheduler", ToJson(scheduler_->Stats())},
          {"server", {{"clients", server_->client_count()}, {"requests", server_->requests_served()},
                      {"events_dropped", events_.dropped()}}}};
}

Json Daemon::Status() const {
  const double uptime = std::chrono::duration<double>(std::chrono::steady_clock::now() - started_).count();
  return {{"version", Version()},
          {"uptime_s", uptime},
          {"pid", static_cast<int64_t>(::getpid())},
          {"config", config_.config_path.string()},
          {"socket", config_.server.socket_path.string()},
          {"data_dir", config_.data_dir.string()},
          {"log_level",
           [this] {
             std::lock_guard lock(log_level_mutex_);
             return config_.log_level;
           }()},
          {"drivers", DriversJson()},
          {"threads",
           {{"server", HeartbeatJson(server_->heartbeat())},
            {"scheduler", HeartbeatJson(scheduler_->heartbeat())},
            {"navigator", HeartbeatJson(navigator_->heartbeat())}}},
          {"healthy", Healthy(2.0)},
          {"navigator", navigator_->Status()},
          {"stats", StatsJson()}};
}

void Daemon::RegisterCommands() {
  device_commands_->Register(commands_);
  commands_.Register("help", "list the commands and their arguments", {},
                     [this](const CommandContext&, const Json&) { return commands_.Describe(); });
  commands_.Register("status", "version, uptime, configuration, drivers, thread health and stats", {},
                     [this](const CommandContext&, const Json&) { return Status(); });
  std::string stream_list;
  for (const std::string& stream : protocol::StreamNames())
    stream_list += (stream_list.empty() ? "" : ", ") + stream;
  const std::vector<ArgSpec> stream_args = {
      {"streams", ArgType::kStringList, true, "event streams: " + stream_list}};
  auto check_streams = [stream_list](const Json& args) {
    std::vector<std::string> streams = args["streams"].get<std::vector<std::string>>();
    const std::vector<std::string>& known = protocol::StreamNames();
    for (const auto& stream : streams) {
      if (std::find(known.begin(), known.end(), stream) == known.end()) {
        throw protocol::CommandError(protocol::kInvalidArgs,
                                     "unknown stream \"" + stream + "\" (streams: " + stream_list + ")");
      }
    }
    return streams;
  };
  commands_.Register("subscribe", "receive events of the named streams on this connection", stream_args,
                     [this, check_streams](const CommandContext& context, const Json& args) {
                       auto streams = check_streams(args);
                       server_->Subscribe(context.client_id, streams);
                       return Json{{"subscribed", streams}};
                     });
  commands_.Register("unsubscribe", "stop events of the named streams on this connection", stream_args,
                     [this, check_streams](const CommandContext& context, const Json& args) {
                       auto streams = check_streams(args);
                       server_->Unsubscribe(context.client_id, streams);
                       return Json{{"unsubscribed", streams}};
                     });
  commands_.Register("goto", "drive to a map node; progress comes as \"nav\" events on this connection",
                     {{"node", ArgType::kString, true, "name of the destination node"}},
                     [this](const CommandContext& context, const Json& args) {
                       const std::string node = args["node"].get<std::string>();
                       if (node.empty()) throw protocol::CommandError(protocol::kInvalidArgs, "goto: \"node\" is empty");
                       try {
                         const uint64_t goal = navigator_->Submit(node, context.client_id);
                         return Json{{"goal_id", goal}, {"node", node}, {"state", "accepted"}};
                       } catch (const GoalError& error) {
                         throw ToCommandError(error);
                       }
                     });
  commands_.Register("cancel", "cancel a running goal", {{"goal_id", ArgType::kInteger, true, "id from goto"}},
                     [this](const CommandContext&, const Json& args) {
                       const int64_t goal = args["goal_id"].get<int64_t>();
                       if (goal <= 0) throw protocol::CommandError(protocol::kNotFound, "no goal " + std::to_string(goal));
                       try {
                         navigator_->Cancel(static_cast<uint64_t>(goal));
                       } catch (const GoalError& error) {
                         throw ToCommandError(error);
                       }
                       return Json{{"goal_id", goal}, {"cancel_requested", true}};
                     });
  commands_.Register("shutdown", "stop the daemon (if daemon.allow_shutdown)", {},
                     [this](const CommandContext&, const Json&) {
                       if (!config_.allow_shutdown) {
                         throw protocol::CommandError(protocol::kNotAllowed,
                                                      "shutdown is disabled by daemon.allow_shutdown = false");
                       }
                       Logger("daemon")->info("shutdown requested by a client");
                       RequestStop();
                       return Json{{"shutting_down", true}};
                     });
}

}  // namespace robotd
