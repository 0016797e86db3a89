#pragma once
// What can go wrong talking to a PTU-46, as types a caller can tell apart.
#include <string>

#include "drivers/device_health.h"

namespace robotd::drivers::ptu46 {

// The unit refused a command ("! <message>"); carries the unit's own words,
// e.g. "Maximum allowable Pan position is 3090". The link itself is fine.
class Ptu46Error : public DriverError {
 public:
  Ptu46Error(const std::string& command, const std::string& unit_message)
      : DriverError("ptu46", "unit refused '" + command + "': " + unit_message),
        command_(command),
        unit_message_(unit_message) {}
  const std::string& command() const { return command_; }
  const std::string& unit_message() const { return unit_message_; }

 private:
  std::string command_;
  std::string unit_message_;
};

// No (usable) reply in time: the unit is silent, gone, or the line is garbled.
class Ptu46LinkError : public DriverError {
 public:
  explicit Ptu46LinkError(const std::string& message) : DriverError("ptu46", message) {}
};

// A target outside the limits the unit reported, caught before anything is sent,
// e.g. "pan target 3500 exceeds max 3090 (180.0 deg > 158.9 deg)".
class PanTiltLimitError : public DriverError {
 public:
  explicit PanTiltLimitError(const std::string& message) : DriverError("ptu46", message) {}
};

}  // namespace robotd::drivers::ptu46
