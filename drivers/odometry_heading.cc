#include "drivers/odometry_heading.h"

#include <cassert>
#include <cmath>
#include <numbers>

#include "core/options_check.h"

namespace robotd::drivers {

void OdometryHeadingOptions::Check() const {
  OptionsCheck("OdometryHeadingOptions")
      .InRange("yaw_offset_rad", yaw_offset_rad, -2 * std::numbers::pi, 2 * std::numbers::pi)
      .InRange("max_age", max_age.count(), 0.01, 60);
}

OdometryHeadingOptions ReadOdometryHeadingOptions(ConfigSection section) {
  OdometryHeadingOptions options;
  options.yaw_offset_rad = section.Number("yaw_offset_deg", 0, -360, 360) * std::numbers::pi / 180;
  options.max_age = section.Duration("max_age_s", options.max_age, 0.01, 60);
  return CheckedOptions(section, options);
}

OdometryHeading::OdometryHeading(Base* base, OdometryHeadingOptions options, std::shared_ptr<Clock> clock)
    : Heading("odometry"), base_(base), options_(options), clock_(std::move(clock)) {
  assert(base_ != nullptr && clock_ != nullptr);
  options_.Check();
}

void OdometryHeading::Open() { open_ = true; }
void OdometryHeading::Close() { open_ = false; }

std::optional<double> OdometryHeading::YawRad() {
  if (!open_ || !base_->Health().connected) return std::nullopt;
  const BaseState state = base_->State();
  if (state.timestamp <= Seconds(0) || clock_->Now() - state.timestamp > options_.max_age)
    return std::nullopt;
  return std::remainder(state.odometry.theta_rad + options_.yaw_offset_rad, 2 * std::numbers::pi);
}

DeviceHealth OdometryHeading::Health() const {
  DeviceHealth health = base_->Health();
  if (!health.last_error.empty()) health.last_error = "base: " + health.last_error;
  health.connected = health.connected && open_;
  return health;
}

}  // namespace robotd::drivers
