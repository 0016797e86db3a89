#include "drivers/fault_injecting_camera.h"

#include "core/enum_names.h"
#include "core/logging.h"
#include "core/options_check.h"

namespace robotd::drivers {

namespace {

constexpr EnumName<CameraFault> kFaultNames[] = {
    {CameraFault::kNone, "none"},
    {CameraFault::kStall, "stall"},
    {CameraFault::kWrongSize, "wrong_size"},
    {CameraFault::kVanish, "vanish"},
};

}  // namespace

std::string_view CameraFaultName(CameraFault fault) { return NameIn(kFaultNames, fault, "?"); }

std::optional<CameraFault> ParseCameraFault(std::string_view name) { return ValueIn(kFaultNames, name); }

const std::vector<std::string>& CameraFaultNames() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> list;
    for (const auto& [value, name] : kFaultNames) list.emplace_back(name);
    return list;
  }();
  return names;
}

void FaultInjectingCameraOptions::Check() const {
  OptionsCheck("FaultInjectingCameraOptions").InRange("reconnect_period_s", reconnect_period_s, 0.01, 60);
}

FaultInjectingCamera::FaultInjectingCamera(std::unique_ptr<Camera> camera,
                                           std::shared_ptr<CameraFaultSwitch> faults,
                                           std::shared_ptr<Clock> clock, FaultInjectingCameraOptions options)
    : Camera(camera->Kind()),
      camera_(std::move(camera)),
      faults_(std::move(faults)),
      clock_(clock),
      link_("camera", Seconds((options.Check(), options.reconnect_period_s)), clock,
            {[this] { Connect(); }, [this] { camera_->Close(); }}) {}

void FaultInjectingCamera::Connect() {
  if (faults_->Get() == CameraFault::kVanish) {
    throw DriverError(Kind() + " camera", "no such device (injected fault: vanish)");
  }
  camera_->Open();
}

void FaultInjectingCamera::Open() {
  std::lock_guard lock(device_mutex_);
  link_.MarkOpen();
  if (link_.connected()) return;
  link_.Connect();  // on failure Grab keeps trying
}

void FaultInjectingCamera::Close() {
  std::lock_guard lock(device_mutex_);
  link_.MarkClosed();
  link_.Disconnect();
}

std::optional<Frame> FaultInjectingCamera::Grab(Seconds timeout) {
  std::lock_guard lock(device_mutex_);
  if (!link_.open()) throw DriverError(Kind() + " camera", "not open");
  const CameraFault fault = faults_->Get();
  if (!link_.connected()) {
    if (!link_.ReconnectBefore(clock_->Now() + timeout)) return std::nullopt;
    Logger("camera")->info("{} camera reconnected", Kind());
    return std::nullopt;  // the next Grab streams again
  }
  switch (fault) {
    case CameraFault::kVanish:
      link_.Lost(Kind() + " camera: device gone (injected fault: vanish)");
      throw DriverError(Kind() + " camera", "device gone (injected fault: vanish)");
    case CameraFault::kStall:
      clock_->SleepFor(timeout);
      return std::nullopt;
    case CameraFault::kWrongSize: {
      std::optional<Frame> frame = camera_->Grab(timeout);
      // A transfer cut short: only the first half of the rows arrived.
      if (frame && frame->image.rows > 1)
        frame->image = frame->image.rowRange(0, frame->image.rows / 2).clone();
      return frame;
    }
    case CameraFault::kNone:
      break;
  }
  return camera_->Grab(timeout);
}

DeviceHealth FaultInjectingCamera::Health() const {
  DeviceHealth health = link_.Health();
  if (!health.connected) return health;
  const DeviceHealth inner = camera_->Health();
  health.connected = inner.connected;
  health.errors += inner.errors;
  if (health.last_error.empty()) health.last_error = inner.last_error;
  return health;
}

}  // namespace robotd::drivers
