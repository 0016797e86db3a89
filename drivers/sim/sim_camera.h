#pragma once
// The simulated world's camera: renders the view from the simulated camera pose at each frame
// time, at the camera's rate, with exposure, gain, noise and motion blur.
#include <atomic>
#include <memory>
#include <mutex>

#include "drivers/camera.h"
#include "drivers/sim/camera_effects.h"
#include "drivers/sim/renderer.h"
#include "drivers/sim/simulation.h"

namespace robotd::drivers::sim {

// Exposure at which a frame at 0 dB gain shows the textures as photographed.
inline constexpr double kReferenceExposureS = 1.0 / 60;

struct SimCameraOptions {
  RenderOptions render;  // size and focal length
  double rate_hz = 30;   // DFW-VL500 at 640x480 (thesis ch. 1)
  double exposure_s =
      kReferenceExposureS;      // shutter time; brightness and blur scale with it; at most one frame period
  double gain_db = 0;           // amplifies signal (and nothing else: noise is added after)
  double noise_sigma_dn = 1.5;  // sensor noise, grey levels (0 = none)
  bool motion_blur = true;      // blur by the image motion during the exposure
  uint64_t seed = 1;            // noise
  // Throws std::invalid_argument naming the field (core/options_check.h).
  void Check() const;
};

class SimCamera final : public Camera {
 public:
  // `reports_ptu`: the camera sits on the simulated PTU, so frames carry its pose at exposure.
  SimCamera(std::shared_ptr<Simulation> simulation, SimCameraOptions options, bool reports_ptu);
  void Open() override;
  void Close() override;
  std::optional<Frame> Grab(Seconds timeout) override;
  CameraInfo Info() const override;
  DeviceHealth Health() const override;

  // Exposure and gain changes take effect from the next frame (an auto-exposure loop's knobs).
  void SetExposure(double exposure_s);
  void SetGain(double gain_db);

 private:
  Frame Render(uint64_t index, Seconds middle);

  std::shared_ptr<Simulation> simulation_;
  std::shared_ptr<Clock> clock_;
  const bool reports_ptu_;
  std::mutex grab_mutex_;     // one Grab at a time (render + effects state)
  mutable std::mutex mutex_;  // the fields below
  SimCameraOptions options_;
  uint64_t sequence_ = 0;
  Seconds start_{0};
  std::atomic<bool> open_{false};
  CameraEffects effects_;
};

}  // namespace robotd::drivers::sim
