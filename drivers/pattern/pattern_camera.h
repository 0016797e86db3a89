#pragma once
// A camera without a device and without a world: a drifting synthetic texture at a fixed rate.
// For exercising the frame pipeline (rates, drops, latency) where the rendered world of the
// "sim" driver is not wanted; its images carry no meaning.
#include <memory>
#include <mutex>

#include "core/config_reader.h"
#include "drivers/camera.h"

namespace robotd::drivers {

struct PatternCameraOptions {
  int width_px = 640;  // thesis setup: DFW-VL500 at 640x480
  int height_px = 480;
  double rate_hz = 30;  // DFW-VL500 default rate
  // Throws std::invalid_argument naming the field (core/options_check.h).
  void Check() const;
};

PatternCameraOptions ReadPatternCameraOptions(ConfigSection section);

class PatternCamera final : public Camera {
 public:
  PatternCamera(PatternCameraOptions options, std::shared_ptr<Clock> clock);
  void Open() override;
  void Close() override;
  std::optional<Frame> Grab(Seconds timeout) override;
  CameraInfo Info() const override;
  DeviceHealth Health() const override;

 private:
  PatternCameraOptions options_;
  std::shared_ptr<Clock> clock_;
  mutable std::mutex mutex_;
  bool open_ = false;
  uint64_t sequence_ = 0;
  Seconds start_{0};
  cv::Mat texture_;
};

}  // namespace robotd::drivers
