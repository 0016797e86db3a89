#pragma once
// The robot's yaw in a world-fixed frame, for aligning panoramas (ALV homing needs an external
// compass reference, thesis ch. 4): from odometry, a simulated compass or a magnetic compass.
#include <optional>
#include <string>

#include "drivers/device.h"

namespace robotd::drivers {

class Heading : public Device {
 public:
  using Device::Device;
  // Yaw in radians, counter-clockwise; nullopt when no reading is available now.
  virtual std::optional<double> YawRad() = 0;
};

}  // namespace robotd::drivers
