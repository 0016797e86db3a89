#pragma once
// The simulated Pioneer 2-AT: unicycle kinematics from velocity setpoints, stalls against walls,
// noisy odometry with wheel slip.
#include <atomic>
#include <memory>

#include "drivers/base.h"
#include "drivers/sim/simulation.h"

namespace robotd::drivers::sim {

class SimBase final : public Base {
 public:
  explicit SimBase(std::shared_ptr<Simulation> simulation);
  // Enables the motors and starts odometry at (0, 0, 0).
  void Open() override;
  void Close() override;
  void SetVelocity(double linear_mps, double angular_radps) override;
  void Stop() override;
  BaseState State() override;
  DeviceHealth Health() const override;

 private:
  std::shared_ptr<Simulation> simulation_;
  std::atomic<bool> open_{false};
};

}  // namespace robotd::drivers::sim
