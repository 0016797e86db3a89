#pragma once
// The whole configuration of one daemon: read from TOML, validated, with the command-line
// overrides applied. Loading constructs the drivers (without opening them) so that every
// section, including each driver's, is checked before anything starts.
#include <filesystem>
#include <map>
#include <optional>
#include <string>

#include "daemon/camera_feed.h"
#include "daemon/dashboard_server.h"
#include "daemon/file_access.h"
#include "daemon/goto_task.h"
#include "daemon/panorama_task.h"
#include "daemon/recognition_models.h"
#include "daemon/scheduler.h"
#include "daemon/server.h"
#include "drivers/driver_set.h"

namespace robotd {

// Flags given on the command line win over the file.
struct ConfigOverrides {
  std::optional<std::filesystem::path> socket_path;
  std::optional<std::filesystem::path> data_dir;
  std::optional<std::string> log_level;
};

struct DaemonConfig {
  std::filesystem::path config_path;
  std::filesystem::path data_dir;
  std::string log_level = "info";
  bool allow_shutdown = true;  // whether the `shutdown` command is honoured
  // [daemon] allowed_commands: names, "prefix.*" or "*" (CommandRegistry::SetAllowed).
  std::vector<std::string> allowed_commands = {"*"};
  ServerOptions server;
  // [daemon] file_dirs and max_image_bytes: the files commands may name (data_dir included).
  FileAccessOptions files;
  SchedulerOptions scheduler;
  CameraFeedOptions camera_feed;
  // [navigation]: panoramas and map nodes; output_dir is <data_dir>/panoramas.
  PanoramaTaskOptions panorama;
  // [navigation.localization] and [navigation.homing]: the `localize` and `goto` goals.
  navigation::LocalizerOptions localizer;
  GotoOptions goto_options;
  // [recognition]: model files (relative to data_dir), the fixed method policy; its `workers`
  // key sets scheduler.workers.
  RecognitionOptions recognition;
  // [dashboard]: the browser dashboard (docs/dashboard.md); off unless `listen` is given.
  DashboardOptions dashboard;
  double stats_period_s = 1.0;  // period of the "stats" event stream
  // Refuse to start (naming the file and the reason) when the map, or the model files the policy
  // uses and the selector table, are missing or do not load; else the daemon runs without them.
  bool map_required = false;     // [navigation] map_required
  bool models_required = false;  // [recognition] models_required
  std::map<std::string, std::string> flattened;  // every key as loaded, for SIGHUP diffs
};

struct LoadedConfig {
  DaemonConfig config;
  drivers::DriverSet drivers;
};

// Throws ConfigError naming the file, line and key.
LoadedConfig LoadConfig(const std::filesystem::path& path, const ConfigOverrides& overrides);
// The same reading and checking without constructing the drivers (SIGHUP compares the result
// with the running configuration; a world file is not loaded again).
DaemonConfig CheckConfig(const std::filesystem::path& path, const ConfigOverrides& overrides);

// Keys whose values differ between two loads (added, removed or changed).
std::vector<std::string> ChangedKeys(const std::map<std::string, std::string>& before,
                                     const std::map<std::string, std::string>& after);

}  // namespace robotd
