#pragma once
// The simulated camera on the simulated PTU in a world file, as the panorama tool, its benchmark
// and the navigation tests use them: one Simulation, a clock (stepped: simulated time advances only
// when someone waits, so runs are as fast as the CPU and exactly repeatable; or scaled real time),
// the PTU, the camera and a CameraFrameSource over it. Header-only so that tests and bench programs
// need no extra library.
#include <atomic>
#include <filesystem>
#include <memory>
#include <stdexcept>
#include <string>

#include "core/clock.h"
#include "core/options_check.h"
#include "drivers/sim/sim_camera.h"
#include "drivers/sim/sim_pan_tilt.h"
#include "drivers/sim/simulation.h"
#include "drivers/sim/world_file.h"
#include "navigation/frame_source.h"

namespace robotd::tools::panorama {

// Simulated time that moves only when someone sleeps on it.
class SteppedClock final : public Clock {
 public:
  Seconds Now() const override { return Seconds(now_s_.load()); }
  void SleepFor(Seconds duration) const override {
    double current = now_s_.load();
    while (duration.count() > 0 && !now_s_.compare_exchange_weak(current, current + duration.count())) {
    }
  }
  Seconds ToRealTime(Seconds) const override { return Seconds(0); }

 private:
  mutable std::atomic<double> now_s_{0};
};

struct SimRigOptions {
  drivers::sim::SimulationOptions simulation;  // start_pose is where the robot stands
  drivers::sim::SimCameraOptions camera;       // 640x480, 772.5 px (the thesis camera)
  double time_scale = 0;                       // 0: stepped clock; else simulated s per real s

  // Throws std::invalid_argument naming the field.
  void Check() const {
    OptionsCheck("SimRigOptions").AtLeast("time_scale", time_scale, 0);
    simulation.Check();
    camera.Check();
  }
};

class SimRig {
 public:
  SimRig(std::shared_ptr<const drivers::sim::World> world, const SimRigOptions& options)
      : clock_(options.time_scale > 0 ? MakeScaledClock(options.time_scale)
                                      : std::make_shared<SteppedClock>()),
        simulation_(std::make_shared<drivers::sim::Simulation>(std::move(world), clock_, options.simulation)),
        pan_tilt_(simulation_),
        camera_(simulation_, options.camera, true),
        frames_(camera_, *clock_) {
    options.Check();
    pan_tilt_.Open();
    camera_.Open();
  }
  const Clock& clock() const { return *clock_; }
  drivers::sim::Simulation& simulation() { return *simulation_; }
  drivers::sim::SimPanTilt& pan_tilt() { return pan_tilt_; }
  drivers::sim::SimCamera& camera() { return camera_; }
  navigation::CameraFrameSource& frames() { return frames_; }

 private:
  std::shared_ptr<Clock> clock_;
  std::shared_ptr<drivers::sim::Simulation> simulation_;
  drivers::sim::SimPanTilt pan_tilt_;
  drivers::sim::SimCamera camera_;
  navigation::CameraFrameSource frames_;
};

// The pose of a named spot of `world`; throws std::invalid_argument naming the spot.
inline drivers::Pose2D SpotPose(const drivers::sim::World& world, const std::string& spot) {
  const drivers::sim::Spot* found = world.FindSpot(spot);
  if (found == nullptr)
    throw std::invalid_argument("no spot named \"" + spot + "\" in world \"" + world.name + "\"");
  return found->pose;
}

}  // namespace robotd::tools::panorama
