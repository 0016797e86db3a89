#include "drivers/sim/sim_heading.h"

#include <cmath>
#include <numbers>

#include "core/options_check.h"

namespace robotd::drivers::sim {

void SimHeadingOptions::Check() const {
  OptionsCheck("SimHeadingOptions")
      .InRange("noise_rad", noise_rad, 0, std::numbers::pi)
      .InRange("bias_rad", bias_rad, -std::numbers::pi, std::numbers::pi);
}

SimHeading::SimHeading(std::shared_ptr<Simulation> simulation, SimHeadingOptions options)
    : Heading("sim"), simulation_(std::move(simulation)), options_(options), rng_(options.seed) {
  options_.Check();
}

void SimHeading::Open() { open_ = true; }
void SimHeading::Close() { open_ = false; }

std::optional<double> SimHeading::YawRad() {
  if (!open_) return std::nullopt;
  double yaw = simulation_->TrueBasePose().theta_rad + options_.bias_rad;
  if (options_.noise_rad > 0) {
    std::lock_guard lock(mutex_);
    yaw += options_.noise_rad * normal_(rng_);
  }
  // Wrap into (-pi, pi].
  yaw = std::remainder(yaw, 2 * std::numbers::pi);
  if (yaw <= -std::numbers::pi) yaw += 2 * std::numbers::pi;
  return yaw;
}

DeviceHealth SimHeading::Health() const { return DeviceHealth::WhileOpen(open_); }

}  // namespace robotd::drivers::sim
