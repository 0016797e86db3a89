#pragma once
// Manual control of the devices from a terminal: `ptu.status`, `ptu.move`, `ptu.halt`,
// `base.status`, `base.drive`, `base.stop`. Degrees at this edge, radians inside. Moving
// commands are refused while the navigator owns the device; `base.stop` never is. With a mock
// camera, `sim.camera_fault` injects camera faults (drivers/fault_injecting_camera.h).
#include <chrono>
#include <mutex>
#include <optional>

#include "daemon/command_registry.h"
#include "daemon/device_ownership.h"
#include "drivers/driver_set.h"

namespace robotd {

class DeviceCommands {
 public:
  DeviceCommands(drivers::DriverSet& drivers, DeviceOwnership& ownership) : drivers_(drivers), ownership_(ownership) {}
  void Register(CommandRegistry& registry);
  // Ends a timed manual drive when its duration is up (called from the daemon's tick).
  void Tick();

 private:
  // driver, connected, last_error and owner: what every device's status starts with.
  protocol::Json DeviceStatus(const drivers::Device& device, const std::string& name) const;
  protocol::Json PtuStatus();
  protocol::Json PtuMove(const protocol::Json& args);
  protocol::Json PtuAwait(const protocol::Json& args);
  protocol::Json BaseStatus();
  protocol::Json BaseDrive(const protocol::Json& args);
  protocol::Json SimCameraFault(const std::string& mode, const std::string& fault_names);
  void RequireFree(const std::string& device) const;
  drivers::PanTilt& Ptu() const;
  drivers::Base& BaseDevice() const;

  drivers::DriverSet& drivers_;
  DeviceOwnership& ownership_;
  std::mutex drive_mutex_;
  std::optional<std::chrono::steady_clock::time_point> drive_until_;
};

}  // namespace robotd
