#pragma once
// Configuration of the simulated world and its drivers (keys listed in docs/worlds.md):
//   [sim]      world file, time scale, start spot/pose, camera mounting
//   [base]     with driver = "sim": body size, speed limits, odometry noise, wheel slip
//   [ptu]      with driver = "sim": resolution, limits, speed, acceleration, settling
//   [camera]   with driver = "sim": image size, rate, focal length, exposure, gain, noise, blur
//   [heading]  with driver = "sim": compass noise and bias
// Every value goes through ConfigSection, so errors name file:line:key.
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "core/config_reader.h"
#include "drivers/sim/sim_camera.h"
#include "drivers/sim/sim_heading.h"
#include "drivers/sim/simulation.h"

namespace robotd::drivers::sim {

// What [sim] (plus the sim options of [base] and [ptu] when those sections select "sim") says,
// read and checked without loading the world.
struct SimulationConfig {
  ConfigSection sim;                 // for errors that need the world (an unknown start spot)
  std::filesystem::path world_path;  // a relative path is relative to the configuration file's folder
  double time_scale = 1.0;
  std::string start_spot;          // "" = the world's own start spot
  std::vector<double> start_pose;  // [x_m, y_m, theta_deg], or empty
  SimulationOptions options;       // start_pose filled in by MakeSimulation
};
SimulationConfig ReadSimulationConfig(ConfigSection root, bool base_is_sim, bool pan_tilt_is_sim);

// Loads the world and builds the one Simulation, on a scaled clock, that all sim drivers of a
// DriverSet share.
std::shared_ptr<Simulation> MakeSimulation(const SimulationConfig& config);

SimCameraOptions ReadSimCameraOptions(ConfigSection camera);
SimHeadingOptions ReadSimHeadingOptions(ConfigSection heading);

}  // namespace robotd::drivers::sim
