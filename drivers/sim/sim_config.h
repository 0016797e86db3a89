#pragma once
// Configuration of the simulated world and its drivers (keys listed in docs/worlds.md):
//   [sim]      world file, time scale, start spot/pose, camera mounting
//   [base]     with driver = "sim": body size, speed limits, odometry noise, wheel slip
//   [ptu]      with driver = "sim": resolution, limits, speed, acceleration, settling
//   [camera]   with driver = "sim": image size, rate, focal length, exposure, gain, noise, blur
//   [heading]  with driver = "sim": compass noise and bias
// Every value goes through ConfigSection, so errors name file:line:key.
#include <memory>

#include "core/config_reader.h"
#include "drivers/sim/sim_camera.h"
#include "drivers/sim/sim_heading.h"
#include "drivers/sim/simulation.h"

namespace robotd::drivers::sim {

// Reads [sim] (plus the sim options of [base] and [ptu] when those sections select "sim"), loads
// the world (a relative path is relative to the configuration file's folder) and builds the one
// Simulation, on a scaled clock, that all sim drivers of a DriverSet share.
std::shared_ptr<Simulation> MakeSimulation(ConfigSection root, bool base_is_sim, bool pan_tilt_is_sim);

SimCameraOptions ReadSimCameraOptions(ConfigSection camera);
SimHeadingOptions ReadSimHeadingOptions(ConfigSection heading);

}  // namespace robotd::drivers::sim
