#pragma once
// What every device of a DriverSet is (Camera, PanTilt, Base, Heading): named by its driver, opened
// and closed by the daemon, and reporting its health for `status` and the watchdog.
#include <string>
#include <utility>

#include "drivers/device_health.h"

namespace robotd::drivers {

class Device {
 public:
  // `kind`: the config name of the driver ("sim", "iidc", "ptu46", ...).
  explicit Device(std::string kind) : kind_(std::move(kind)) {}
  virtual ~Device() = default;
  const std::string& Kind() const { return kind_; }
  // Connects (a camera starts streaming). A real driver whose device is missing reports it in
  // Health() and keeps trying (drivers/reconnecting_device.h); what throws is said per interface.
  virtual void Open() = 0;
  virtual void Close() = 0;
  virtual DeviceHealth Health() const = 0;

 private:
  std::string kind_;
};

}  // namespace robotd::drivers
