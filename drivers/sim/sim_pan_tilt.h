#pragma once
// The simulated PTU-46: moves at finite speed and acceleration within the unit's limits, in whole
// motor steps, and rings briefly after stopping; AwaitCompletion returns once it has settled.
#include <atomic>
#include <memory>

#include "drivers/pan_tilt.h"
#include "drivers/sim/simulation.h"

namespace robotd::drivers::sim {

class SimPanTilt final : public PanTilt {
 public:
  explicit SimPanTilt(std::shared_ptr<Simulation> simulation);
  void Open() override;
  void Close() override;
  PanTiltLimits Limits() const override;
  void MoveTo(PanTiltPose target) override;
  bool AwaitCompletion(Seconds timeout) override;
  PanTiltPose Position() override;
  void Halt() override;
  DeviceHealth Health() const override;

 private:
  void RequireOpen() const;
  std::shared_ptr<Simulation> simulation_;
  std::atomic<bool> open_{false};
};

}  // namespace robotd::drivers::sim
