#pragma once
// Hardware-in-the-loop faults for the mock cameras (sim, pattern, file): a camera that stops
// delivering frames while it still answers ("stall", a stuck DMA or a camera whose trigger
// stopped), delivers frames of another size than the negotiated one ("wrong_size", a transfer cut
// short), or vanishes like an unplugged device ("vanish": the link is lost, and every reconnect
// attempt fails until the fault is cleared; the one reconnect policy, drivers/reconnecting_device.h,
// brings it back). A decorator around the mock, so the daemon above sees the same Camera interface
// as with a real one; the daemon's `sim.camera_fault` command flips the switch (docs/protocol.md).
#include <atomic>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "drivers/camera.h"
#include "drivers/reconnecting_device.h"

namespace robotd::drivers {

enum class CameraFault { kNone, kStall, kWrongSize, kVanish };

// "none", "stall", "wrong_size", "vanish".
std::string_view CameraFaultName(CameraFault fault);
std::optional<CameraFault> ParseCameraFault(std::string_view name);
const std::vector<std::string>& CameraFaultNames();

// What the injector (a command, a test) and the camera share. Thread-safe.
class CameraFaultSwitch {
 public:
  void Set(CameraFault fault) { fault_.store(fault); }
  CameraFault Get() const { return fault_.load(); }

 private:
  std::atomic<CameraFault> fault_{CameraFault::kNone};
};

struct FaultInjectingCameraOptions {
  // Between reconnect attempts while the camera is gone, seconds of the driver set's clock
  // (chosen: 0.5 s, twice camera1394's 1 Hz, so a test sees the recovery quickly).
  double reconnect_period_s = 0.5;
  // Throws std::invalid_argument naming the field (core/options_check.h).
  void Check() const;
};

class FaultInjectingCamera final : public Camera {
 public:
  // Reports the wrapped camera's Kind() ("sim", ...) as its own.
  FaultInjectingCamera(std::unique_ptr<Camera> camera, std::shared_ptr<CameraFaultSwitch> faults,
                       std::shared_ptr<Clock> clock, FaultInjectingCameraOptions options = {});
  // Throws DriverError when the camera is "vanished" (Grab keeps trying), like a real one.
  void Open() override;
  void Close() override;
  // stall: waits `timeout`, nullopt. wrong_size: the wrapped camera's frame with only its top
  // half of rows. vanish: the first Grab loses the link (DriverError), later ones try to
  // reconnect at the interval (nullopt while they fail).
  std::optional<Frame> Grab(Seconds timeout) override;
  CameraInfo Info() const override { return camera_->Info(); }
  DeviceHealth Health() const override;

 private:
  void Connect();

  const std::unique_ptr<Camera> camera_;
  const std::shared_ptr<CameraFaultSwitch> faults_;
  const std::shared_ptr<Clock> clock_;
  std::mutex device_mutex_;  // Open, Close and Grab: one at a time
  ReconnectingDevice link_;
};

}  // namespace robotd::drivers
