#pragma once
// What every driver reports about its device, for `status` and for the watchdog.
#include <cstdint>
#include <stdexcept>
#include <string>

namespace robotd::drivers {

// A device failed (I/O error, timeout, the device said no). Carries the device's own words.
class DriverError : public std::runtime_error {
 public:
  DriverError(std::string device, const std::string& message)
      : std::runtime_error(device + ": " + message), device_(std::move(device)) {}
  const std::string& device() const { return device_; }

 private:
  std::string device_;
};

struct DeviceHealth {
  bool connected = false;     // the device answers
  std::string last_error;     // empty when none since the last (re)connect
  uint64_t errors = 0;        // errors since start-up
  uint64_t reconnects = 0;    // successful reconnects since start-up

  // The health of a device that cannot fail (simulated, generated): connected while open.
  static DeviceHealth WhileOpen(bool open) {
    DeviceHealth health;
    health.connected = open;
    return health;
  }
};

}  // namespace robotd::drivers
