#include "daemon/daemon_config.h"

#include <cstdint>

#include "core/logging.h"
#include "core/units.h"
#include "daemon/runtime_paths.h"

namespace robotd {

namespace daemon_config {

void ReadLocalization(ConfigSection section, const std::string& detectors, navigation::LocalizerOptions& options) {
  options.detectors = detectors;  // the place features the panoramas have
  const std::string mode = section.Choice("mode", "top_k", {"top_k", "any_time", "exhaustive"});
  options.mode = mode == "top_k"      ? navigation::VerificationMode::kTopK
                 : mode == "any_time" ? navigation::VerificationMode::kAnyTime
                                      : navigation::VerificationMode::kExhaustive;
  options.top_k = static_cast<int>(section.Integer("top_k", options.top_k, 1, 10000));
  options.time_budget_s = section.Number("time_budget_s", options.time_budget_s, 0.01, 600);
  options.accept_inliers = static_cast<int>(section.Integer("accept_inliers", options.accept_inliers, 1, 100000));
}

void ReadHoming(ConfigSection section, GotoOptions& options) {
  navigation::HomingOptions& homing = options.homing;
  homing.step_m = section.Number("step_m", homing.step_m, 0.01, 5);
  homing.max_steps = static_cast<int>(section.Integer("max_steps", homing.max_steps, 1, 100000));
  homing.max_path_ratio = section.Number("max_path_ratio", homing.max_path_ratio, 1, 1000);
  homing.alv.filter = navigation::ParseElevationFilter(
      section.Choice("filter", "full", {"full", "lower", "upper", "band"}));
  homing.seed = static_cast<uint64_t>(section.Integer("seed", 1, 0, INT64_MAX));
  options.homing_detectors = section.String("detectors", options.homing_detectors);
  const std::string alignment = section.Choice("alignment", "auto", {"auto", "heading", "visual_compass"});
  options.alignment = alignment == "auto"      ? AlignmentMode::kAuto
                      : alignment == "heading" ? AlignmentMode::kHeading
                                               : AlignmentMode::kVisualCompass;
  options.approach = section.Bool("approach", options.approach);
  const std::string vector_source = section.Choice("home_vector", "essential", {"essential", "alv", "matched_alv"});
  options.vector_source = vector_source == "alv"           ? GotoOptions::VectorSource::kAlv
                          : vector_source == "matched_alv" ? GotoOptions::VectorSource::kMatchedAlv
                                                           : GotoOptions::VectorSource::kEssential;
  options.timeout_s = section.Number("timeout_s", options.timeout_s, 1, 86400);
  options.min_confidence = section.Number("min_confidence", options.min_confidence, 0, 1);
  options.replan_confidence = section.Number("replan_confidence", options.replan_confidence, 0, 1);
  options.relocalize_moves =
      static_cast<int>(section.Integer("relocalize_moves", options.relocalize_moves, 0, 20));
  options.relocalize_step_m = section.Number("relocalize_step_m", options.relocalize_step_m, 0.05, 5);
  options.motion.linear_speed_mps = section.Number("speed_mps", options.motion.linear_speed_mps, 0.01, 2);
  options.motion.angular_speed_radps =
      section.Number("turn_rate_deg_s", options.motion.angular_speed_radps / kDegree, 3, 340) * kDegree;
}

// [dashboard]; token_file is resolved against the data directory by the caller.
void ReadDashboard(ConfigSection section, DashboardOptions& options) {
  const std::string listen = section.String("listen", "");
  options.enabled = !listen.empty();
  if (options.enabled) {
    // HOST:PORT, or [IPv6]:PORT.
    const size_t colon = listen.rfind(':');
    std::string host = colon == std::string::npos ? "" : listen.substr(0, colon);
    if (host.size() >= 2 && host.front() == '[' && host.back() == ']') host = host.substr(1, host.size() - 2);
    const std::string port = colon == std::string::npos ? "" : listen.substr(colon + 1);
    const bool digits = !port.empty() && port.size() <= 5 && port.find_first_not_of("0123456789") == std::string::npos;
    if (host.empty() || !digits || std::stoi(port) > 65535) {
      section.Fail("listen", "must be \"HOST:PORT\" (e.g. \"127.0.0.1:8080\"; port 0 picks a free one), got \"" +
                                 listen + "\"");
    }
    options.host = host;
    options.port = std::stoi(port);
  }
  options.allow_remote = section.Bool("allow_remote", options.allow_remote);
  if (options.enabled && !options.allow_remote && options.host != "localhost" && options.host != "::1" &&
      options.host.rfind("127.", 0) != 0) {
    section.Fail("listen", "\"" + options.host +
                               "\" is not a loopback address; set allow_remote = true to serve other hosts");
  }
  options.token = section.String("token", options.token);
  options.token_file = section.String("token_file", "");
  options.threads = static_cast<int>(section.Integer("threads", options.threads, 2, 64));
  options.max_streams = static_cast<int>(section.Integer("max_streams", options.max_streams, 1, 64));
  options.events.queue_messages =
      static_cast<size_t>(section.Integer("event_queue", static_cast<int64_t>(options.events.queue_messages), 2, 1 << 16));
  options.frames.max_rate_hz = section.Number("frame_rate_hz", options.frames.max_rate_hz, 0.1, 30);
  options.frames.jpeg_quality = static_cast<int>(section.Integer("jpeg_quality", options.frames.jpeg_quality, 1, 100));
  options.frames.max_width_px = static_cast<int>(section.Integer("frame_width_px", options.frames.max_width_px, 16, 8192));
}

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
  config.server.read_only_socket_path = daemon.String("read_only_socket", "");
  config.server = CheckedOptions(daemon, config.server);
  config.allowed_commands = daemon.StringArray("allowed_commands", config.allowed_commands);
  for (const std::string& dir : daemon.StringArray("file_dirs", {})) {
    if (!std::filesystem::path(dir).is_absolute()) daemon.Fail("file_dirs", "\"" + dir + "\" is not an absolute path");
    config.files.dirs.emplace_back(dir);
  }
  config.files.max_image_bytes =
      static_cast<uint64_t>(daemon.Integer("max_image_bytes", static_cast<int64_t>(config.files.max_image_bytes),
                                           1024, int64_t{4} << 30));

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
  // The method selector's table (docs/method_selector.md), resolved against the data directory below.
  const std::string selector_table = recognition.String("selector_table", "");
  config.models_required = recognition.Bool("models_required", false);
  config.recognition = CheckedOptions(recognition, config.recognition);
  config.scheduler = CheckedOptions(recognition, config.scheduler);

  ConfigSection navigation = root.Section("navigation");
  PanoramaTaskOptions& panorama = config.panorama;
  panorama.panorama.detectors = navigation.String("detectors", panorama.panorama.detectors);
  panorama.acquisition.sweep.overlap_fraction =
      navigation.Number("overlap", panorama.acquisition.sweep.overlap_fraction, 0, 0.9);
  panorama.acquisition.settle_time_s = navigation.Number("settle_time_s", panorama.acquisition.settle_time_s, 0, 10);
  panorama.acquisition.frame_timeout_s =
      navigation.Number("frame_timeout_s", panorama.acquisition.frame_timeout_s, 0.01, 60);
  panorama.focal_length_px = navigation.Number("focal_length_px", 0, 0, 1e5);
  config.map_required = navigation.Bool("map_required", false);
  ReadLocalization(navigation.Section("localization"), panorama.panorama.detectors, config.localizer);
  ReadHoming(navigation.Section("homing"), config.goto_options);

  ConfigSection dashboard = root.Section("dashboard");
  ReadDashboard(dashboard, config.dashboard);

  if (drivers != nullptr) {
    *drivers = drivers::MakeDrivers(root);
  } else {
    drivers::CheckDriverConfig(root);
  }
  doc.RejectUnknownKeys();
  config.flattened = doc.Flatten();

  if (overrides.socket_path) config.server.socket_path = *overrides.socket_path;
  if (overrides.data_dir) config.data_dir = *overrides.data_dir;
  config.files.data_dir = config.data_dir;
  config.files = CheckedOptions(daemon, config.files);
  if (!selector_table.empty()) config.scheduler.selector_table = ModelPath(config.data_dir, selector_table);
  config.panorama.output_dir = config.data_dir / "panoramas";
  config.panorama = CheckedOptions(navigation, config.panorama);
  config.goto_options.picture_path = config.data_dir / "goto" / "last-goto.png";
  config.localizer = CheckedOptions(navigation.Section("localization"), config.localizer);
  if (!config.dashboard.token_file.empty()) {
    config.dashboard.token_file = std::filesystem::absolute(ModelPath(config.data_dir, config.dashboard.token_file));
  }
  config.dashboard = CheckedOptions(dashboard, config.dashboard);
  config.goto_options = CheckedOptions(navigation.Section("homing"), config.goto_options);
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
