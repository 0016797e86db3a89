#pragma once
// What every device of a DriverSet is (Camera, PanTilt, Base, Heading): named by its driver, opened
// and closed by the daemon, and reporting its health for `status` and the watchdog.
#include <string>

#include "drivers/device_health.h"

namespace robotd::drivers {

class Device {
 public:
  virtual ~Device() = default;
  // The config name of the driver ("sim", "iidc", "ptu46", ...).
  virtual std::string Kind() const = 0;
  // Connects (a camera starts streaming). A real driver whose device is missing reports it in
  // Health() and keeps trying (drivers/reconnecting_device.h); what throws is said per interface.
  virtual void Open() = 0;
  virtual void Close() = 0;
  virtual DeviceHealth Health() const = 0;
};

}  // namespace robotd::drivers
