#include "daemon/daemon_config.h"

#include "core/logging.h"
#include "daemon/runtime_paths.h"

namespace robotd {

namespace daemon_config {

// Reads and checks the whole file; constructs the drivers into `drivers` when given, else only
// checks their sections.
DaemonConfig Read(const std::filesystem::path& path, const ConfigOverrides& overrides,
                  drivers::DriverSet* drivers) {
  ConfigDocument doc = ConfigDocument::Load(path);
  ConfigSection root = doc.Root();
  DaemonConfig config;
  config.config_path = std::filesystem::absolute(path);

  ConfigSection daemon = root.Section("daemon");
  const std::string socket = daemon.String("socket", "");
  config.server.socket_path = socket.empty() ? DefaultSocketPath() : std::filesystem::path(socket);
  const std::string data_dir = daemon.String("data_dir", "");
  config.data_dir = data_dir.empty() ? DefaultDataDir() : std::filesystem::path(data_dir);
  config.log_level = daemon.Choice("log_level", "info", LogLevelNames());
  config.allow_shutdown = daemon.Bool("allow_shutdown", true);
  config.server.max_clients = static_cast<size_t>(daemon.Integer("max_clients", 64, 1, 4096));
  config.server.max_line_bytes = static_cast<size_t>(daemon.Integer("max_line_bytes", 64 * 1024, 256, 16 << 20));
  config.server = CheckedOptions(daemon, config.server);

  ConfigSection scheduler = root.Section("scheduler");
  config.scheduler.frame_budget_ms = scheduler.Number("frame_budget_ms", 0, 0, 10000);
  config.stats_period_s = scheduler.Number("stats_period_s", 1.0, 0.05, 3600);
  config.scheduler = CheckedOptions(scheduler, config.scheduler);

  ConfigSection recognition = root.Section("recognition");
  RecognitionOptions& models = config.recognition;
  models.enabled = recognition.Bool("enabled", models.enabled);
  models.policy = recognition.Choice("policy", models.policy, PolicyNames());
  models.objects = recognition.String("objects", models.objects.string());
  models.vocabulary_tree = recognition.String("vocabulary_tree", models.vocabulary_tree.string());
  models.vocabulary_database = recognition.String("vocabulary_database", models.vocabulary_database.string());
  models.build_from_world = recognition.Bool("build_from_world", models.build_from_world);
  config.scheduler.workers = static_cast<int>(recognition.Integer("workers", 0, 0, 64));
  config.scheduler.worker_nice =
      static_cast<int>(recognition.Integer("worker_nice", config.scheduler.worker_nice, 0, 19));
  config.recognition = CheckedOptions(recognition, config.recognition);
  config.scheduler = CheckedOptions(recognition, config.scheduler);

  ConfigSection navigation = root.Section("navigation");
  PanoramaTaskOptions& panorama = config.panorama;
  panorama.panorama.detectors = navigation.String("detectors", panorama.panorama.detectors);
  panorama.acquisition.sweep.overlap_fraction =
      navigation.Number("overlap", panorama.acquisition.sweep.overlap_fraction, 0, 0.9);
  panorama.acquisition.settle_time_s = navigation.Number("settle_time_s", panorama.acquisition.settle_time_s, 0, 10);
  panorama.focal_length_px = navigation.Number("focal_length_px", 0, 0, 1e5);

  if (drivers != nullptr) {
    *drivers = drivers::MakeDrivers(root);
  } else {
    drivers::CheckDriverConfig(root);
  }
  doc.RejectUnknownKeys();
  config.flattened = doc.Flatten();

  if (overrides.socket_path) config.server.socket_path = *overrides.socket_path;
  if (overrides.data_dir) config.data_dir = *overrides.data_dir;
  config.panorama.output_dir = config.data_dir / "panoramas";
  config.panorama = CheckedOptions(navigation, config.panorama);
  if (overrides.log_level) {
    if (!ParseLogLevel(*overrides.log_level)) {
      throw ConfigError("--log-level: must be one of " + LogLevelList() + ", got \"" + *overrides.log_level +
                        "\"");
    }
    config.log_level = *overrides.log_level;
  }
  return config;
}

}  // namespace daemon_config

LoadedConfig LoadConfig(const std::filesystem::path& path, const ConfigOverrides& overrides) {
  LoadedConfig loaded;
  loaded.config = daemon_config::Read(path, overrides, &loaded.drivers);
  return loaded;
}

DaemonConfig CheckConfig(const std::filesystem::path& path, const ConfigOverrides& overrides) {
  return daemon_config::Read(path, overrides, nullptr);
}

std::vector<std::string> ChangedKeys(const std::map<std::string, std::string>& before,
                                     const std::map<std::string, std::string>& after) {
  std::vector<std::string> changed;
  for (const auto& [key, value] : before) {
    auto found = after.find(key);
    if (found == after.end() || found->second != value) changed.push_back(key);
  }
  for (const auto& [key, value] : after) {
    if (!before.contains(key)) changed.push_back(key);
  }
  return changed;
}

}  // namespace robotd
