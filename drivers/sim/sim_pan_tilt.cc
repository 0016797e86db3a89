#include "drivers/sim/sim_pan_tilt.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>

namespace robotd::drivers::sim {

SimPanTilt::SimPanTilt(std::shared_ptr<Simulation> simulation)
    : PanTilt("sim"), simulation_(std::move(simulation)) {}

void SimPanTilt::Open() { open_ = true; }

void SimPanTilt::Close() {
  if (open_) simulation_->HaltPanTilt();
  open_ = false;
}

void SimPanTilt::RequireOpen() const {
  if (!open_) throw DriverError("sim ptu", "not open");
}

PanTiltLimits SimPanTilt::Limits() const { return simulation_->PanTiltLimitsNow(); }

void SimPanTilt::MoveTo(PanTiltPose target) {
  RequireOpen();
  if (!simulation_->MovePanTilt(target)) {
    const PanTiltLimits limits = simulation_->PanTiltLimitsNow();
    constexpr double kDeg = 180 / std::numbers::pi;
    std::ostringstream message;
    message << "target pan " << target.pan_rad * kDeg << " deg, tilt " << target.tilt_rad * kDeg
            << " deg is outside the limits (pan " << limits.pan_min_rad * kDeg << ".."
            << limits.pan_max_rad * kDeg << " deg, tilt " << limits.tilt_min_rad * kDeg << ".."
            << limits.tilt_max_rad * kDeg << " deg)";
    throw DriverError("sim ptu", message.str());
  }
}

bool SimPanTilt::AwaitCompletion(Seconds timeout) {
  RequireOpen();
  const std::shared_ptr<Clock>& clock = simulation_->clock();
  const Seconds deadline = clock->Now() + timeout;
  // Sleeps in slices so that a move commanded from another thread meanwhile is noticed.
  const Seconds slice(0.05);
  while (true) {
    const Seconds settled = simulation_->PanTiltSettledAt();
    const Seconds now = clock->Now();
    if (now >= settled) return true;
    if (now >= deadline) return false;
    clock->SleepFor(std::min({settled - now, deadline - now, slice}));
  }
}

PanTiltPose SimPanTilt::Position() {
  RequireOpen();
  return simulation_->ReportedPanTilt();
}

void SimPanTilt::Halt() {
  RequireOpen();
  simulation_->HaltPanTilt();
}

DeviceHealth SimPanTilt::Health() const { return DeviceHealth::WhileOpen(open_); }

}  // namespace robotd::drivers::sim
