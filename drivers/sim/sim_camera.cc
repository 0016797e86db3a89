#include "drivers/sim/sim_camera.h"

#include <algorithm>
#include <cmath>

#include "core/options_check.h"

namespace robotd::drivers::sim {

void SimCameraOptions::Check() const {
  OptionsCheck("SimCameraOptions")
      .InRange("render.width_px", render.width_px, 16, 4096)
      .InRange("render.height_px", render.height_px, 16, 4096)
      .InRange("render.focal_length_px", render.focal_length_px, 10, 100000)
      .InRange("rate_hz", rate_hz, 0.1, 240)
      .InRange("exposure_s", exposure_s, 1e-5, 10)
      .InRange("gain_db", gain_db, -20, 40)
      .InRange("noise_sigma_dn", noise_sigma_dn, 0, 100);
  render.Check();
}

SimCamera::SimCamera(std::shared_ptr<Simulation> simulation, SimCameraOptions options, bool reports_ptu)
    : Camera("sim"),
      simulation_(std::move(simulation)),
      clock_(simulation_->clock()),
      reports_ptu_(reports_ptu),
      options_(options),
      effects_(cv::Size(options.render.width_px, options.render.height_px), options.seed) {
  options_.Check();
  options_.exposure_s = std::clamp(options_.exposure_s, 1e-6, 1.0 / options_.rate_hz);
}

void SimCamera::Open() {
  std::lock_guard lock(mutex_);
  start_ = clock_->Now();
  sequence_ = 0;
  open_ = true;
}

void SimCamera::Close() { open_ = false; }

void SimCamera::SetExposure(double exposure_s) {
  std::lock_guard lock(mutex_);
  options_.exposure_s = std::clamp(exposure_s, 1e-6, 1.0 / options_.rate_hz);
}

void SimCamera::SetGain(double gain_db) {
  std::lock_guard lock(mutex_);
  options_.gain_db = std::clamp(gain_db, -20.0, 40.0);
}

std::optional<Frame> SimCamera::Grab(Seconds timeout) {
  std::lock_guard grab(grab_mutex_);
  if (!open_) throw DriverError("sim camera", "not open");
  Seconds start{0};
  uint64_t last = 0;
  double rate_hz = 0;
  {
    std::lock_guard lock(mutex_);
    start = start_, last = sequence_, rate_hz = options_.rate_hz;
  }
  const Seconds period(1.0 / rate_hz);
  const Seconds now = clock_->Now();
  // Frame k is exposed around start + k * period. Return the newest one already exposed if it is
  // newer than the last returned (older ones are dropped, as a camera's ring buffer does), else
  // wait for the next one.
  const auto exposed = static_cast<uint64_t>(std::max(0.0, std::floor((now - start) / period)));
  const uint64_t index = std::max(exposed, last + 1);
  const Seconds due = start + period * static_cast<double>(index);
  if (due - now > timeout) {
    clock_->SleepFor(timeout);
    return std::nullopt;
  }
  if (due > now) clock_->SleepFor(due - now);
  if (!open_) return std::nullopt;
  Frame frame = Render(index, due);
  std::lock_guard lock(mutex_);
  sequence_ = index;
  return frame;
}

Frame SimCamera::Render(uint64_t index, Seconds middle) {
  SimCameraOptions options;
  {
    std::lock_guard lock(mutex_);
    options = options_;
  }
  const ExposureState exposure = simulation_->Exposure(middle, Seconds(options.exposure_s));
  RenderOptions render = options.render;
  render.brightness *= options.exposure_s / kReferenceExposureS * std::pow(10.0, options.gain_db / 20);
  render.lighting = exposure.lighting;
  Frame frame;
  frame.image = RenderView(simulation_->world(), exposure.middle, render);
  if (options.motion_blur) {
    const CameraPose& pose = exposure.middle;
    const cv::Vec3d axis(std::cos(pose.tilt_rad) * std::cos(pose.yaw_rad),
                         std::cos(pose.tilt_rad) * std::sin(pose.yaw_rad), std::sin(pose.tilt_rad));
    const double depth = DistanceAlongRay(simulation_->world(), pose.position_m, axis);
    ApplyMotionBlur(frame.image, ImageMotionPx(exposure.start, exposure.end, depth, render));
  }
  effects_.AddNoise(frame.image, options.noise_sigma_dn);
  frame.timestamp = middle;
  frame.sequence = index;
  if (reports_ptu_) frame.ptu_at_exposure = exposure.reported_ptu;
  return frame;
}

CameraInfo SimCamera::Info() const {
  std::lock_guard lock(mutex_);
  return CameraInfo{options_.render.width_px, options_.render.height_px, options_.rate_hz,
                    options_.render.focal_length_px};
}

DeviceHealth SimCamera::Health() const { return DeviceHealth::WhileOpen(open_); }

}  // namespace robotd::drivers::sim
