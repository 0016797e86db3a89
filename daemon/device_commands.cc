#include "daemon/device_commands.h"

#include <cmath>
#include <numbers>

#include "core/logging.h"
#include "core/units.h"

namespace robotd {
namespace {

using protocol::Json;

double Deg(double rad) { return rad / kDegree; }
double Rad(double deg) { return deg * kDegree; }

// Runs a driver call and turns its failure into a device_error reply.
template <typename F>
auto OnDevice(F&& call) {
  try {
    return call();
  } catch (const drivers::DriverError& error) {
    throw protocol::CommandError(protocol::kDeviceError, error.what());
  }
}

std::string Range(double min_rad, double max_rad) {
  char text[64];
  std::snprintf(text, sizeof(text), "[%.2f, %.2f] deg", Deg(min_rad), Deg(max_rad));
  return text;
}

}  // namespace

Json DeviceCommands::DeviceStatus(const drivers::Device& device, const std::string& name) const {
  const drivers::DeviceHealth health = device.Health();
  return {{"driver", device.Kind()},
          {"connected", health.connected},
          {"last_error", health.last_error},
          {"owner", ownership_.Owner(name).value_or("")}};
}

drivers::PanTilt& DeviceCommands::Ptu() const {
  if (!drivers_.pan_tilt) throw protocol::CommandError(protocol::kNotFound, "no pan-tilt unit configured ([ptu] driver = \"none\")");
  return *drivers_.pan_tilt;
}

drivers::Base& DeviceCommands::BaseDevice() const {
  if (!drivers_.base) throw protocol::CommandError(protocol::kNotFound, "no base configured ([base] driver = \"none\")");
  return *drivers_.base;
}

void DeviceCommands::RequireFree(const std::string& device) const {
  if (auto owner = ownership_.Owner(device)) {
    throw protocol::CommandError(protocol::kBusy, "the " + device + " is owned by the " + *owner +
                                                      "; cancel its goal first (base.stop always works)");
  }
}

Json DeviceCommands::PtuStatus() {
  drivers::PanTilt& ptu = Ptu();
  Json status = DeviceStatus(ptu, "ptu");
  if (status["connected"].get<bool>()) {
    const drivers::PanTiltLimits limits = ptu.Limits();
    const drivers::PanTiltPose pose = OnDevice([&] { return ptu.Position(); });
    status["pan_deg"] = Deg(pose.pan_rad);
    status["tilt_deg"] = Deg(pose.tilt_rad);
    status["limits"] = {{"pan_min_deg", Deg(limits.pan_min_rad)},   {"pan_max_deg", Deg(limits.pan_max_rad)},
                        {"tilt_min_deg", Deg(limits.tilt_min_rad)}, {"tilt_max_deg", Deg(limits.tilt_max_rad)},
                        {"pan_resolution_deg", Deg(limits.pan_resolution_rad)},
                        {"tilt_resolution_deg", Deg(limits.tilt_resolution_rad)},
                        {"max_pan_speed_dps", Deg(limits.max_pan_speed_rad_s)},
                        {"max_tilt_speed_dps", Deg(limits.max_tilt_speed_rad_s)}};
  }
  return status;
}

Json DeviceCommands::PtuMove(const Json& args) {
  drivers::PanTilt& ptu = Ptu();
  RequireFree("ptu");
  if (!ptu.Health().connected) throw protocol::CommandError(protocol::kDeviceError, "pan-tilt unit is not connected");
  const drivers::PanTiltLimits limits = ptu.Limits();
  drivers::PanTiltPose target = OnDevice([&] { return ptu.Position(); });
  if (args.contains("pan_deg")) target.pan_rad = Rad(args["pan_deg"].get<double>());
  if (args.contains("tilt_deg")) target.tilt_rad = Rad(args["tilt_deg"].get<double>());
  if (target.pan_rad < limits.pan_min_rad || target.pan_rad > limits.pan_max_rad) {
    throw protocol::CommandError(protocol::kInvalidArgs, "pan " + std::to_string(Deg(target.pan_rad)) +
                                                             " deg is outside " + Range(limits.pan_min_rad, limits.pan_max_rad));
  }
  if (target.tilt_rad < limits.tilt_min_rad || target.tilt_rad > limits.tilt_max_rad) {
    throw protocol::CommandError(protocol::kInvalidArgs, "tilt " + std::to_string(Deg(target.tilt_rad)) +
                                                             " deg is outside " + Range(limits.tilt_min_rad, limits.tilt_max_rad));
  }
  OnDevice([&] {
    ptu.MoveTo(target);
    return 0;
  });
  return {{"target", {{"pan_deg", Deg(target.pan_rad)}, {"tilt_deg", Deg(target.tilt_rad)}}}, {"moving", true}};
}

Json DeviceCommands::PtuAwait(const Json& args) {
  drivers::PanTilt& ptu = Ptu();
  // Commands run on the server thread: a client polls rather than blocking everyone else.
  const double timeout_s = args.value("timeout_s", 0.0);
  if (!(timeout_s >= 0 && timeout_s <= 0.2)) {
    throw protocol::CommandError(protocol::kInvalidArgs, "timeout_s must be in [0, 0.2]");
  }
  // The driver's own completion: the unit reports its target reached (PTU-46) or the simulated
  // axes have stopped and settled.
  const bool completed = OnDevice([&] { return ptu.AwaitCompletion(Seconds(timeout_s)); });
  const drivers::PanTiltPose pose = OnDevice([&] { return ptu.Position(); });
  return {{"completed", completed}, {"pan_deg", Deg(pose.pan_rad)}, {"tilt_deg", Deg(pose.tilt_rad)}};
}

Json DeviceCommands::BaseStatus() {
  drivers::Base& base = BaseDevice();
  Json status = DeviceStatus(base, "base");
  if (status["connected"].get<bool>()) {
    const drivers::BaseState state = OnDevice([&] { return base.State(); });
    status["odometry"] = {{"x_m", state.odometry.x_m}, {"y_m", state.odometry.y_m},
                          {"theta_deg", Deg(state.odometry.theta_rad)}};
    status["linear_mps"] = state.linear_mps;
    status["angular_dps"] = Deg(state.angular_radps);
    status["stalled"] = state.stalled;
    status["motors_enabled"] = state.motors_enabled;
    status["battery_v"] = state.battery_v;
  }
  std::lock_guard lock(drive_mutex_);
  status["manual_drive"] = drive_until_.has_value();
  return status;
}

Json DeviceCommands::BaseDrive(const Json& args) {
  drivers::Base& base = BaseDevice();
  RequireFree("base");
  const double linear = args.value("linear_mps", 0.0);
  const double angular_dps = args.value("angular_dps", 0.0);
  const double duration = args.value("duration_s", 1.0);
  // A manual drive always ends by itself: a lost terminal must not leave the robot driving.
  if (std::abs(linear) > 1.0) throw protocol::CommandError(protocol::kInvalidArgs, "linear_mps must be in [-1, 1]");
  if (std::abs(angular_dps) > 180) throw protocol::CommandError(protocol::kInvalidArgs, "angular_dps must be in [-180, 180]");
  if (!(duration > 0 && duration <= 10)) throw protocol::CommandError(protocol::kInvalidArgs, "duration_s must be in (0, 10]");
  OnDevice([&] {
    base.SetVelocity(linear, Rad(angular_dps));
    return 0;
  });
  std::lock_guard lock(drive_mutex_);
  drive_until_ = std::chrono::steady_clock::now() + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                                         std::chrono::duration<double>(duration));
  return {{"linear_mps", linear}, {"angular_dps", angular_dps}, {"duration_s", duration}};
}

void DeviceCommands::Tick() {
  {
    std::lock_guard lock(drive_mutex_);
    if (!drive_until_ || std::chrono::steady_clock::now() < *drive_until_) return;
    drive_until_.reset();
  }
  try {
    if (drivers_.base) drivers_.base->Stop();
  } catch (const std::exception& error) {
    Logger("daemon")->error("ending a manual drive: stopping the base failed: {}", error.what());
  }
}

void DeviceCommands::Register(CommandRegistry& registry) {
  registry.Register("ptu.status", "pan-tilt position (deg), limits and health", {},
                    [this](const CommandContext&, const Json&) { return PtuStatus(); }, CommandAccess::kRead);
  registry.Register("ptu.move", "start an absolute pan-tilt move (refused while the navigator owns the unit)",
                    {{"pan_deg", ArgType::kNumber, false, "pan target in degrees (left positive)"},
                     {"tilt_deg", ArgType::kNumber, false, "tilt target in degrees (up positive)"}},
                    [this](const CommandContext&, const Json& args) { return PtuMove(args); });
  registry.Register(
      "ptu.await", "whether the last pan-tilt move has completed and settled (waits at most timeout_s)",
      {{"timeout_s", ArgType::kNumber, false, "seconds to wait for completion, 0 to 0.2 (default 0)"}},
      [this](const CommandContext&, const Json& args) { return PtuAwait(args); }, CommandAccess::kRead);
  registry.Register("ptu.halt", "stop the pan-tilt unit where it is", {}, [this](const CommandContext&, const Json&) {
    drivers::PanTilt& ptu = Ptu();
    RequireFree("ptu");
    OnDevice([&] {
      ptu.Halt();
      return 0;
    });
    return Json{{"halted", true}};
  }, CommandAccess::kStop);
  registry.Register("base.status", "odometry, speeds, stall, battery and health of the base", {},
                    [this](const CommandContext&, const Json&) { return BaseStatus(); }, CommandAccess::kRead);
  registry.Register("base.drive", "drive at a velocity for a while, then stop (refused while the navigator owns the base)",
                    {{"linear_mps", ArgType::kNumber, false, "forward speed, m/s, |v| <= 1"},
                     {"angular_dps", ArgType::kNumber, false, "turn rate, deg/s, counter-clockwise positive"},
                     {"duration_s", ArgType::kNumber, false, "seconds before the base stops by itself (default 1, max 10)"}},
                    [this](const CommandContext&, const Json& args) { return BaseDrive(args); });
  registry.Register("base.stop", "stop the base now (always allowed)", {}, [this](const CommandContext&, const Json&) {
    drivers::Base& base = BaseDevice();
    {
      std::lock_guard lock(drive_mutex_);
      drive_until_.reset();
    }
    OnDevice([&] {
      base.Stop();
      return 0;
    });
    return Json{{"stopped", true}};
  }, CommandAccess::kStop);
  std::string fault_names;
  for (const std::string& name : drivers::CameraFaultNames()) fault_names += (fault_names.empty() ? "" : ", ") + name;
  registry.Register("sim.camera_fault",
                    "simulator only: make the mock camera fail like hardware (stall, wrong_size, vanish), or heal it (none)",
                    {{"mode", ArgType::kString, true, fault_names}},
                    [this, fault_names](const CommandContext&, const Json& args) {
                      return SimCameraFault(args["mode"].get<std::string>(), fault_names);
                    });
}

Json DeviceCommands::SimCameraFault(const std::string& mode, const std::string& fault_names) {
  if (!drivers_.camera_faults) {
    const std::string kind = drivers_.camera ? drivers_.camera->Kind() : "none";
    throw protocol::CommandError(protocol::kNotAllowed, "sim.camera_fault needs a mock camera (sim, pattern or file); "
                                                        "this daemon's camera is \"" + kind + "\"");
  }
  const std::optional<drivers::CameraFault> fault = drivers::ParseCameraFault(mode);
  if (!fault) {
    throw protocol::CommandError(protocol::kInvalidArgs, "unknown mode \"" + mode + "\" (modes: " + fault_names + ")");
  }
  const drivers::CameraFault was = drivers_.camera_faults->Get();
  drivers_.camera_faults->Set(*fault);
  if (*fault != was) Logger("sim")->warn("camera fault injected: {} (was {})", mode, drivers::CameraFaultName(was));
  return Json{{"mode", mode}, {"previous", std::string(drivers::CameraFaultName(was))}};
}

}  // namespace robotd
