#include "drivers/pattern/pattern_camera.h"

#include <cmath>
#include <opencv2/imgproc.hpp>

#include "core/options_check.h"
#include "drivers/frame_pacing.h"

namespace robotd::drivers {

void PatternCameraOptions::Check() const {
  OptionsCheck("PatternCameraOptions")
      .InRange("width_px", width_px, 16, 4096)
      .InRange("height_px", height_px, 16, 4096)
      .InRange("rate_hz", rate_hz, 0.1, 1000);
}

PatternCameraOptions ReadPatternCameraOptions(ConfigSection section) {
  PatternCameraOptions options;
  options.width_px = static_cast<int>(section.Integer("width_px", options.width_px, 16, 4096));
  options.height_px = static_cast<int>(section.Integer("height_px", options.height_px, 16, 4096));
  options.rate_hz = section.Number("rate_hz", options.rate_hz, 0.1, 1000);
  return CheckedOptions(section, options);
}

PatternCamera::PatternCamera(PatternCameraOptions options, std::shared_ptr<Clock> clock)
    : Camera("pattern"), options_(options), clock_(std::move(clock)) {
  options_.Check();
}

void PatternCamera::Open() {
  std::lock_guard lock(mutex_);
  // Twice the frame size so that a moving crop of it drifts across the view.
  texture_.create(options_.height_px * 2, options_.width_px * 2, CV_8UC3);
  cv::RNG rng(7);
  rng.fill(texture_, cv::RNG::UNIFORM, 0, 255);
  cv::GaussianBlur(texture_, texture_, cv::Size(0, 0), 3.0);
  start_ = clock_->Now();
  sequence_ = 0;
  open_ = true;
}

void PatternCamera::Close() {
  std::lock_guard lock(mutex_);
  open_ = false;
}

std::optional<Frame> PatternCamera::Grab(Seconds timeout) {
  std::unique_lock lock(mutex_);
  if (!open_) throw DriverError("pattern camera", "not open");
  const Seconds period(1.0 / options_.rate_hz);
  const std::optional<uint64_t> due_index =
      AwaitDueFrame(*clock_, lock, start_, period, sequence_ + 1, timeout);
  if (!due_index) return std::nullopt;
  const uint64_t index = *due_index;
  const Seconds due = start_ + period * static_cast<double>(index);
  sequence_ = index;
  Frame frame;
  const int dx = static_cast<int>(index * 3 % static_cast<uint64_t>(options_.width_px));
  const int dy = static_cast<int>(index % static_cast<uint64_t>(options_.height_px));
  texture_(cv::Rect(dx, dy, options_.width_px, options_.height_px)).copyTo(frame.image);
  frame.timestamp = due;
  frame.sequence = index;
  return frame;
}

CameraInfo PatternCamera::Info() const {
  return CameraInfo{options_.width_px, options_.height_px, options_.rate_hz, 0};
}

DeviceHealth PatternCamera::Health() const {
  std::lock_guard lock(mutex_);
  return DeviceHealth::WhileOpen(open_);
}

}  // namespace robotd::drivers
