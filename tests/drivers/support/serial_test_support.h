#pragma once
// Small helpers shared by the serial driver tests (PTU-46, P2OS).
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <thread>

#include "core/clock.h"

namespace robotd::drivers::fakes {

// A fresh path in the test's temporary folder for a simulator's pty link.
inline std::string UniqueLinkPath(const std::string& stem) {
  static int counter = 0;
  return (std::filesystem::path(::testing::TempDir()) /
          (stem + "_" + std::to_string(::getpid()) + "_" + std::to_string(++counter)))
      .string();
}

// A serial driver talking to its byte-level simulator over a pty: Start() brings both up (the
// driver with `driver_options_` when a test set them, else with `make_driver_options` for the
// simulator's path); the driver goes before the simulator.
template <typename Simulator, typename SimulatorOptions, typename Driver, typename DriverOptions>
class SerialDriverTest : public ::testing::Test {
 protected:
  using MakeDriver = std::function<std::unique_ptr<Driver>(const DriverOptions&)>;
  using MakeOptions = std::function<DriverOptions(const std::string& path)>;
  SerialDriverTest(MakeOptions make_driver_options, MakeDriver make_driver)
      : make_driver_options_(std::move(make_driver_options)), make_driver_(std::move(make_driver)) {}

  void StartSimulatorAndDriver(const SimulatorOptions& simulator) {
    sim_ = std::make_unique<Simulator>(simulator, MakeSteadyClock());
    driver_ = make_driver_(driver_options_ ? *driver_options_ : make_driver_options_(sim_->Path()));
    driver_->Open();
  }
  void TearDown() override {
    driver_.reset();
    sim_.reset();
  }

  std::optional<DriverOptions> driver_options_;
  std::unique_ptr<Simulator> sim_;
  std::unique_ptr<Driver> driver_;

 private:
  MakeOptions make_driver_options_;
  MakeDriver make_driver_;
};

}  // namespace robotd::drivers::fakes
