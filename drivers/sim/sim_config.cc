#include "drivers/sim/sim_config.h"

#include <filesystem>
#include <numbers>

#include "core/logging.h"
#include "core/units.h"
#include "drivers/sim/world_file.h"

namespace robotd::drivers::sim {
namespace {

SimBaseOptions ReadSimBaseOptions(ConfigSection base) {
  SimBaseOptions options;
  options.radius_m = base.Number("radius_m", options.radius_m, 0.05, 2);
  options.body_height_m = base.Number("body_height_m", options.body_height_m, 0.05, 3);
  options.max_linear_mps = base.Number("max_linear_mps", options.max_linear_mps, 0.01, 5);
  options.max_angular_radps =
      base.Number("max_angular_deg_s", options.max_angular_radps / kDegree, 1, 1000) * kDegree;
  options.linear_accel_mps2 = base.Number("linear_accel_mps2", options.linear_accel_mps2, 0.01, 20);
  options.angular_accel_radps2 =
      base.Number("angular_accel_deg_s2", options.angular_accel_radps2 / kDegree, 1, 5000) * kDegree;
  options.odometry_noise_m_per_sqrt_m =
      base.Number("odometry_noise_m_per_sqrt_m", options.odometry_noise_m_per_sqrt_m, 0, 1);
  options.odometry_noise_rad_per_sqrt_m =
      base.Number("odometry_noise_deg_per_sqrt_m", options.odometry_noise_rad_per_sqrt_m / kDegree, 0, 45) *
      kDegree;
  options.odometry_noise_rad_per_sqrt_rad =
      base.Number("odometry_noise_deg_per_sqrt_deg",
                  options.odometry_noise_rad_per_sqrt_rad / std::sqrt(kDegree), 0, 10) *
      std::sqrt(kDegree);
  options.wheel_slip = base.Number("wheel_slip", options.wheel_slip, 0, 0.5);
  options.seed = static_cast<uint64_t>(base.Integer("seed", static_cast<int64_t>(options.seed), 0, INT64_MAX));
  return CheckedOptions(base, options);
}

SimPanTiltOptions ReadSimPanTiltOptions(ConfigSection ptu) {
  SimPanTiltOptions options;
  options.pan_resolution_arcsec = ptu.Number("pan_resolution_arcsec", options.pan_resolution_arcsec, 1, 3600);
  options.tilt_resolution_arcsec = ptu.Number("tilt_resolution_arcsec", options.tilt_resolution_arcsec, 1, 3600);
  options.pan_min_steps = static_cast<int>(ptu.Integer("pan_min_steps", options.pan_min_steps, -1000000, 0));
  options.pan_max_steps = static_cast<int>(ptu.Integer("pan_max_steps", options.pan_max_steps, 1, 1000000));
  options.tilt_min_steps = static_cast<int>(ptu.Integer("tilt_min_steps", options.tilt_min_steps, -1000000, 0));
  options.tilt_max_steps = static_cast<int>(ptu.Integer("tilt_max_steps", options.tilt_max_steps, 1, 1000000));
  options.speed_steps_s = ptu.Number("speed_steps_s", options.speed_steps_s, 1, 100000);
  options.acceleration_steps_s2 = ptu.Number("acceleration_steps_s2", options.acceleration_steps_s2, 1, 1000000);
  options.settle_time_s = ptu.Number("settle_time_s", options.settle_time_s, 0, 5);
  options.settle_amplitude_rad =
      ptu.Number("settle_amplitude_deg", options.settle_amplitude_rad / kDegree, 0, 5) * kDegree;
  return CheckedOptions(ptu, options);
}

}  // namespace

SimulationConfig ReadSimulationConfig(ConfigSection root, bool base_is_sim, bool pan_tilt_is_sim) {
  ConfigSection sim = root.Section("sim");
  std::filesystem::path world_path = sim.String("world", "worlds/multi_room.toml");
  if (world_path.is_relative()) world_path = std::filesystem::path(root.SourceName()).parent_path() / world_path;
  const double time_scale = sim.Number("time_scale", 1.0, 0.01, 1000);
  const std::string start_spot = sim.String("start_spot", "");
  const std::vector<double> start_pose = sim.NumberArray("start_pose", {});
  if (!start_pose.empty()) {
    if (!start_spot.empty()) sim.Fail("start_pose", "give either start_spot or start_pose, not both");
    if (start_pose.size() != 3) sim.Fail("start_pose", "must be [x_m, y_m, theta_deg]");
  }
  SimulationOptions options;
  const std::vector<double> axes = sim.NumberArray("camera_axes_m", {options.mount.axes_m.x, options.mount.axes_m.y, options.mount.axes_m.z});
  if (axes.size() != 3) sim.Fail("camera_axes_m", "must be [forward, left, up] in metres");
  options.mount.axes_m = {axes[0], axes[1], axes[2]};
  options.mount.optical_forward_m = sim.Number("camera_forward_m", options.mount.optical_forward_m, -1, 1);
  options.mount.optical_up_m = sim.Number("camera_up_m", options.mount.optical_up_m, -1, 1);
  if (base_is_sim) options.base = ReadSimBaseOptions(root.Section("base"));
  if (pan_tilt_is_sim) options.pan_tilt = ReadSimPanTiltOptions(root.Section("ptu"));
  return SimulationConfig{sim, world_path, time_scale, start_spot, start_pose, CheckedOptions(sim, options)};
}

std::shared_ptr<Simulation> MakeSimulation(const SimulationConfig& config) {
  ConfigSection sim = config.sim;
  const std::filesystem::path& world_path = config.world_path;
  SimulationOptions options = config.options;
  std::shared_ptr<const World> world;
  try {
    world = std::make_shared<const World>(LoadWorld(world_path));
  } catch (const ConfigError& error) {
    // A world file that cannot be opened is a problem of this key; errors inside it name the world file.
    if (!std::filesystem::exists(world_path)) sim.Fail("world", "cannot open world file " + world_path.string());
    throw;
  }
  if (!config.start_pose.empty()) {
    options.start_pose = {config.start_pose[0], config.start_pose[1], config.start_pose[2] * kDegree};
  } else {
    const std::string spot_name = config.start_spot.empty() ? world->start_spot : config.start_spot;
    const Spot* spot = world->FindSpot(spot_name);
    if (spot == nullptr && !spot_name.empty()) sim.Fail("start_spot", "world " + world_path.string() + " has no spot named \"" + spot_name + "\"");
    if (spot != nullptr) options.start_pose = spot->pose;
  }
  Logger("sim")->info("world \"{}\" from {}: {} panels, {} slabs, {} textures, {} spots; time scale {}",
                      world->name, world_path.string(), world->panels.size(), world->slabs.size(),
                      world->textures.size(), world->spots.size(), config.time_scale);
  return std::make_shared<Simulation>(world, MakeScaledClock(config.time_scale), options);
}

SimCameraOptions ReadSimCameraOptions(ConfigSection camera) {
  SimCameraOptions options;
  options.render.width_px = static_cast<int>(camera.Integer("width_px", options.render.width_px, 16, 4096));
  options.render.height_px = static_cast<int>(camera.Integer("height_px", options.render.height_px, 16, 4096));
  options.render.focal_length_px = camera.Number("focal_length_px", options.render.focal_length_px, 10, 100000);
  options.render.bilinear = camera.Bool("bilinear", options.render.bilinear);
  options.rate_hz = camera.Number("rate_hz", options.rate_hz, 0.1, 240);
  options.exposure_s = camera.Number("exposure_s", options.exposure_s, 1e-5, 10);
  if (options.exposure_s > 1.0 / options.rate_hz) camera.Fail("exposure_s", "must not exceed one frame period (1 / rate_hz)");
  options.gain_db = camera.Number("gain_db", options.gain_db, -20, 40);
  options.noise_sigma_dn = camera.Number("noise_sigma", options.noise_sigma_dn, 0, 100);
  options.motion_blur = camera.Bool("motion_blur", options.motion_blur);
  options.seed = static_cast<uint64_t>(camera.Integer("seed", static_cast<int64_t>(options.seed), 0, INT64_MAX));
  return CheckedOptions(camera, options);
}

SimHeadingOptions ReadSimHeadingOptions(ConfigSection heading) {
  SimHeadingOptions options;
  options.noise_rad = heading.Number("noise_deg", options.noise_rad / kDegree, 0, 180) * kDegree;
  options.bias_rad = heading.Number("bias_deg", options.bias_rad / kDegree, -180, 180) * kDegree;
  options.seed = static_cast<uint64_t>(heading.Integer("seed", static_cast<int64_t>(options.seed), 0, INT64_MAX));
  return CheckedOptions(heading, options);
}

}  // namespace robotd::drivers::sim
