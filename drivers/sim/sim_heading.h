#pragma once
// A simulated compass: the robot's true yaw plus a constant bias and fresh Gaussian noise per
// reading (both zero gives the true yaw).
#include <atomic>
#include <memory>
#include <mutex>
#include <random>

#include "drivers/heading.h"
#include "drivers/sim/simulation.h"

namespace robotd::drivers::sim {

struct SimHeadingOptions {
  double noise_rad = 0.0175;  // std. dev. per reading (1 deg; chosen, a good magnetic compass indoors)
  double bias_rad = 0;        // constant offset (a magnetic disturbance)
  uint64_t seed = 2;
  // Throws std::invalid_argument naming the field (core/options_check.h).
  void Check() const;
};

class SimHeading final : public Heading {
 public:
  SimHeading(std::shared_ptr<Simulation> simulation, SimHeadingOptions options);
  void Open() override;
  void Close() override;
  // In (-pi, pi]; nullopt while closed.
  std::optional<double> YawRad() override;
  DeviceHealth Health() const override;

 private:
  std::shared_ptr<Simulation> simulation_;
  SimHeadingOptions options_;
  std::atomic<bool> open_{false};
  std::mutex mutex_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
};

}  // namespace robotd::drivers::sim
