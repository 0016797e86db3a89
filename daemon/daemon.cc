#include "daemon/daemon.h"

#include <unistd.h>

#include <algorithm>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "core/logging.h"
#include "daemon/systemd_notify.h"
#include "drivers/sim/simulation.h"

namespace robotd {

using protocol::Json;

namespace {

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
    : config_(std::move(loaded.config)),
      overrides_(std::move(overrides)),
      drivers_(std::move(loaded.drivers)),
      map_(config_.data_dir / "map.rbtmap") {
  // OpenCV's own pool (TBB on Debian) would put its threads beside the daemon's loops and workers
  // on a 2-core laptop: the work is split by the daemon instead (measured: a second OpenCV thread
  // shortens a DoG frame by at most 1.3-1.5x and costs as much CPU; docs/features.md "DoG speed").
  // It also keeps ThreadSanitizer off TBB's uninstrumented hand-offs.
  cv::setNumThreads(1);
  server_ = std::make_unique<Server>(config_.server, commands_, events_);
  camera_feed_ = std::make_unique<CameraFeed>(config_.camera_feed, *drivers_.camera, drivers_.pan_tilt.get(),
                                              drivers_.base.get(), drivers_.heading.get());
  std::shared_ptr<FrameMailbox> scheduler_frames = camera_feed_->AddConsumer("scheduler");
  std::shared_ptr<FrameMailbox> navigator_frames = camera_feed_->AddConsumer("navigator");
  // Recognition: the models (built from the simulated world's posters when missing), the fixed
  // method policy and the worker pool (cores - 1 workers by default, each running OpenCV on its
  // own thread only: see cv::setNumThreads above).
  models_ = std::make_unique<RecognitionModelStore>(
      config_.recognition, config_.data_dir, drivers_.simulation ? &drivers_.simulation->world() : nullptr);
  files_ = std::make_unique<FileAccess>(config_.files);
  recognition_ = std::make_unique<RecognitionCommands>(*models_, events_, ownership_, *files_);
  scheduler_ = std::make_unique<Scheduler>(config_.scheduler, *drivers_.camera, *scheduler_frames, drivers_.clock,
                                           recognition_->Policy(), recognition_->Workers(), recognition_->Sink());
  navigator_ = std::make_unique<Navigator>(events_, ownership_);
  device_commands_ = std::make_unique<DeviceCommands>(drivers_, ownership_);
  localization_ = std::make_unique<LocalizationService>(map_, config_.localizer);
  navigation_commands_ = std::make_unique<NavigationCommands>(
      NavigationCommandsDeps{*navigator_, map_, drivers_, *navigator_frames, ownership_, *localization_,
                             config_.panorama, config_.goto_options, config_.data_dir, *files_});
  RegisterCommands();
  try {
    commands_.SetAllowed(config_.allowed_commands);
  } catch (const std::invalid_argument& error) {
    throw ConfigError(config_.config_path.string() + ": daemon.allowed_commands: " + error.what());
  }
  if (config_.dashboard.enabled) {
    // A mailbox like any consumer's: the page's encoder can only miss frames, never hold the feed.
    std::shared_ptr<FrameMailbox> dashboard_frames = camera_feed_->AddConsumer("dashboard");
    dashboard_ = std::make_unique<DashboardServer>(
        config_.dashboard, *server_, map_, dashboard_frames,
        drivers_.simulation ? WorldPlanJson(drivers_.simulation->world()) : Json(nullptr));
    server_->SetEventObserver([this](const Event& event) { dashboard_->OnEvent(event); });
  }
}

Daemon::~Daemon() { Stop(); }

void Daemon::CheckRequiredFiles() {
  if (config_.map_required) {
    const std::filesystem::path path = map_.path();
    if (const auto error = map_.load_error()) {
      throw std::runtime_error("the map is required ([navigation] map_required) and " + path.string() +
                               " does not load: " + *error);
    }
    if (!std::filesystem::exists(path)) {
      throw std::runtime_error("the map is required ([navigation] map_required) and " + path.string() +
                               " does not exist");
    }
  }
  if (config_.models_required && config_.recognition.enabled) {
    // Loaded once, by the store that runs on them (they can be hundreds of MB).
    const std::vector<std::string> errors = models_->LoadBeforeStart();
    if (!errors.empty()) {
      throw std::runtime_error("the recognition models are required ([recognition] models_required): " +
                               errors.front());
    }
    if (!config_.scheduler.selector_table.empty()) {
      try {
        scheduler_->LoadSelectorBeforeStart();
      } catch (const std::exception& error) {
        throw std::runtime_error(std::string("the selector table is required ([recognition] models_required): ") +
                                 error.what());
      }
    }
  }
}

void Daemon::Start() {
  started_ = std::chrono::steady_clock::now();
  last_stats_ = last_watchdog_ = started_;
  watchdog_interval_ = WatchdogInterval();
  std::error_code ec;
  std::filesystem::create_directories(config_.data_dir, ec);
  if (ec) Logger("daemon")->warn("cannot create data directory {}: {}", config_.data_dir.string(), ec.message());
  map_.Load();
  CheckRequiredFiles();
  server_->Bind();
  if (dashboard_) {
    // Not fatal: the robot works without its dashboard (e.g. under the shipped systemd unit,
    // which allows only Unix sockets; docs/dashboard.md says how to allow it).
    try {
      dashboard_->Bind();
    } catch (const std::exception& error) {
      dashboard_error_ = error.what();
      Logger("daemon")->error("{}; running without the dashboard", error.what());
    }
  }
  OpenDrivers();
  running_ = true;
  camera_feed_->Start();
  models_->Start();
  scheduler_->Start();
  navigator_->Start();
  server_->Start();
  if (dashboard_ && dashboard_error_.empty()) dashboard_->Start();
  Logger("daemon")->info("robotd {} started (config {}, data {})", Version(), config_.config_path.string(),
                         config_.data_dir.string());
}

void Daemon::Stop() {
  if (!running_) return;
  running_ = false;
  // The shutdown order, stated here only: first what commands motion (the navigator's goal, its
  // cancellation takes effect within 0.3 s), then the frame work (recognition), then the base is
  // stopped (a robot must not keep driving while the rest winds down), then the socket (whose
  // clients could command the base until now: it is stopped again if they did), then the camera
  // feed, then the devices. The dashboard goes before all of them: its pages can command motion
  // (through the command server) and must not while the rest winds down.
  if (dashboard_) dashboard_->Stop();
  navigator_->Stop();
  scheduler_->Stop();
  models_->Stop();
  StopBase();
  server_->Stop();
  StopBase();
  camera_feed_->Stop();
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
  for (const Heartbeat* heartbeat :
       {&server_->heartbeat(), &camera_feed_->heartbeat(), &scheduler_->heartbeat(), &navigator_->heartbeat()}) {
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
  // A change of the camera's state (stalled, wrong_size, disconnected, streaming) goes out at once.
  const bool camera_changed = camera_feed_->TakeHealthChange();
  if (camera_changed || now - last_stats_ >= std::chrono::duration<double>(config_.stats_period_s)) {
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
    // The model files are read again on every SIGHUP (a changed [recognition] key still needs a restart).
    models_->RequestReload();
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
  const CameraFeedStats camera = camera_feed_->Stats();
  SchedulerStats scheduler = scheduler_->Stats();
  scheduler.camera_errors = camera.camera_errors;
  return {{"scheduler", ToJson(scheduler)},
          {"camera", ToJson(camera)},
          {"server", {{"clients", server_->client_count()}, {"requests", server_->requests_served()},
                      {"events_dropped", events_.dropped()},
                      {"events_missed_by_slow_clients", server_->events_missed()}}}};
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
            {"camera", HeartbeatJson(camera_feed_->heartbeat())},
            {"scheduler", HeartbeatJson(scheduler_->heartbeat())},
            {"navigator", HeartbeatJson(navigator_->heartbeat())}}},
          {"healthy", Healthy(2.0)},
          {"navigator", NavigatorJson()},
          {"recognition", models_->Status()},
          {"stats", StatsJson()},
          {"dashboard", DashboardJson()}};
}

Json Daemon::DashboardJson() const {
  if (!dashboard_) return nullptr;
  Json json = dashboard_->Status();
  if (!dashboard_error_.empty()) json["error"] = dashboard_error_;
  return json;
}

Json Daemon::NavigatorJson() const {
  Json json = navigator_->Status();
  json["map"] = map_.path().string();
  json["map_nodes"] = map_.Read([](const navigation::TopologicalMap& map) { return map.nodes().size(); });
  if (auto error = map_.load_error()) json["map_error"] = *error;
  return json;
}

void Daemon::RegisterCommands() {
  device_commands_->Register(commands_);
  commands_.Register("help", "list the commands and their arguments", {},
                     [this](const CommandContext&, const Json&) { return commands_.Describe(); }, CommandAccess::kRead);
  commands_.Register("status", "version, uptime, configuration, drivers, thread health and stats", {},
                     [this](const CommandContext&, const Json&) { return Status(); }, CommandAccess::kRead);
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
  // subscribe and unsubscribe: the same arguments and checks, opposite actions.
  for (const bool on : {true, false}) {
    const std::string name = on ? "subscribe" : "unsubscribe";
    commands_.Register(
        name,
        on ? "receive events of the named streams on this connection" : "stop events of the named streams on this connection",
        stream_args,
        [this, check_streams, on, name](const CommandContext& context, const Json& args) {
          auto streams = check_streams(args);
          if (on) {
            server_->Subscribe(context.client_id, streams);
          } else {
            server_->Unsubscribe(context.client_id, streams);
          }
          return Json{{name + "d", streams}};
        },
        CommandAccess::kRead);
  }
  navigation_commands_->Register(commands_);
  recognition_->Register(commands_, *scheduler_);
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
