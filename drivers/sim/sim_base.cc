#include "drivers/sim/sim_base.h"

namespace robotd::drivers::sim {

SimBase::SimBase(std::shared_ptr<Simulation> simulation) : Base("sim"), simulation_(std::move(simulation)) {}

void SimBase::Open() {
  simulation_->SetBaseVelocity(0, 0);
  simulation_->ResetOdometry();
  open_ = true;
}

void SimBase::Close() {
  if (open_) simulation_->SetBaseVelocity(0, 0);
  open_ = false;
}

void SimBase::SetVelocity(double linear_mps, double angular_radps) {
  if (!open_) throw DriverError("sim base", "not open");
  simulation_->SetBaseVelocity(linear_mps, angular_radps);
}

void SimBase::Stop() {
  if (!open_) throw DriverError("sim base", "not open");
  simulation_->SetBaseVelocity(0, 0);
}

BaseState SimBase::State() {
  BaseState state = simulation_->BaseStateNow();
  state.motors_enabled = open_;
  return state;
}

DeviceHealth SimBase::Health() const { return DeviceHealth::WhileOpen(open_); }

}  // namespace robotd::drivers::sim
