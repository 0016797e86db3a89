#pragma once
// The devices the daemon owns, built from configuration. Which implementation sits behind each
// interface (real hardware, the simulated world, a replay) is decided here and nowhere above.
#include <memory>

#include "core/clock.h"
#include "core/config_reader.h"
#include "drivers/base.h"
#include "drivers/camera.h"
#include "drivers/fault_injecting_camera.h"
#include "drivers/heading.h"
#include "drivers/pan_tilt.h"

namespace robotd::drivers {

namespace sim {
class Simulation;
}

struct DriverSet {
  std::shared_ptr<Clock> clock;       // the time all drivers of this set share
  std::unique_ptr<Camera> camera;     // never null
  std::unique_ptr<PanTilt> pan_tilt;  // null when [ptu] driver = "none"
  std::unique_ptr<Base> base;         // null when [base] driver = "none"
  std::unique_ptr<Heading> heading;   // null when [heading] driver = "none"
  // The simulated world's truth (true pose, lighting, ...) when any driver is "sim", else null.
  std::shared_ptr<sim::Simulation> simulation;
  // The fault switch of a mock camera ("sim", "pattern", "file": drivers/fault_injecting_camera.h),
  // null for a real one: `sim.camera_fault` flips it.
  std::shared_ptr<CameraFaultSwitch> camera_faults;
};

// Reads and validates [camera], [ptu], [base], [heading] (and the sections the chosen drivers
// need) and constructs the drivers without touching any device: Open() does that.
DriverSet MakeDrivers(ConfigSection root);
// The same reading and checking, without constructing anything (no world loaded, no device
// touched): what a configuration reload needs to compare and report.
void CheckDriverConfig(ConfigSection root);

// The driver names each section accepts, for documentation and error messages.
const std::vector<std::string>& CameraDriverNames();
const std::vector<std::string>& PanTiltDriverNames();
const std::vector<std::string>& BaseDriverNames();
const std::vector<std::string>& HeadingDriverNames();

}  // namespace robotd::drivers
