#include "drivers/p2os/p2os_base.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "core/locked_copy.h"
#include "core/logging.h"
#include "core/options_check.h"
#include "core/units.h"

namespace robotd::drivers {

namespace {

constexpr Seconds kReadSlice{0.05};
constexpr Seconds kWriteTimeout{0.5};

std::string Format(double seconds) {
  char text[32];
  std::snprintf(text, sizeof text, "%.2f s", seconds);
  return text;
}

double SecondsBetween(std::chrono::steady_clock::time_point from, std::chrono::steady_clock::time_point to) {
  return std::chrono::duration<double>(to - from).count();
}

}  // namespace

void P2osOptions::Check() const {
  serial.Check();
  const OptionsCheck check("P2osOptions");
  check
      .That(subclass.empty() || p2os::ParamsForSubclass(subclass).has_value(), "subclass",
            "must be empty or a known subclass, got \"" + subclass + "\"")
      .InRange("sync_step_timeout", sync_step_timeout.count(), 0.01, 10)
      .InRange("sync_attempts", sync_attempts, 1, 100)
      .InRange("connect_timeout", connect_timeout.count(), 0.1, 60)
      .That(connect_timeout >= sync_step_timeout, "connect_timeout",
            "must be at least sync_step_timeout (" + Format(sync_step_timeout.count()) + "), got " +
                Format(connect_timeout.count()))
      .InRange("keepalive_period", keepalive_period.count(), 0.01, 0.5)
      // Above 2 s the robot's default watchdog could trip and resume before the gap is noticed.
      .InRange("max_send_gap", max_send_gap.count(), 0.02, 2)
      // A link-loop step without data waits one read slice before its keep-alive, so the gap
      // between our packets reaches keepalive_period + the slice in normal running.
      .That(max_send_gap > keepalive_period + kReadSlice, "max_send_gap",
            "must be longer than keepalive_period + " + Format(kReadSlice.count()) + " s (" +
                Format((keepalive_period + kReadSlice).count()) + "), got " + Format(max_send_gap.count()))
      .InRange("sip_timeout", sip_timeout.count(), 0.05, 10)
      .InRange("reconnect_period", reconnect_period.count(), 0.01, 60)
      .InRange("close_delay", close_delay.count(), 0, 1)
      .InRange("max_linear_mps", max_linear_mps, 0.01, 1.2)
      .InRange("max_angular_radps", max_angular_radps, 1 * kDegree, 300 * kDegree);
}

P2osOptions ReadP2osOptions(ConfigSection section) {
  P2osOptions o;
  o.serial = ReadSerialPortOptions(section, 9600);
  std::vector<std::string> subclasses = {""};
  for (const auto& name : p2os::KnownSubclasses()) subclasses.push_back(name);
  o.subclass = section.Choice("subclass", "", subclasses);
  o.sync_step_timeout = section.Duration("sync_step_timeout_s", o.sync_step_timeout, 0.01, 10);
  o.sync_attempts = static_cast<int>(section.Integer("sync_attempts", o.sync_attempts, 1, 100));
  o.connect_timeout = section.Duration("connect_timeout_s", o.connect_timeout, 0.1, 60);
  o.max_send_gap = section.Duration("max_send_gap_s", o.max_send_gap, 0.02, 2);
  // The robot resends nothing on its own; ARIA's 500 ms state reflection is the upper bound.
  o.keepalive_period = section.Duration("keepalive_period_s", o.keepalive_period, 0.01, 0.5);
  o.sip_timeout = section.Duration("sip_timeout_s", o.sip_timeout, 0.05, 10);
  o.reconnect_period = section.Duration("reconnect_period_s", o.reconnect_period, 0.01, 60);
  o.close_delay = section.Duration("close_delay_s", o.close_delay, 0, 1);
  o.enable_motors = section.Bool("enable_motors", o.enable_motors);
  o.max_linear_mps = section.Number("max_linear_mps", o.max_linear_mps, 0.01, 1.2);
  o.max_angular_radps = section.Number("max_angular_deg_s", o.max_angular_radps / kDegree, 1, 300) * kDegree;
  return CheckedOptions(section, o);
}

P2osBase::P2osBase(P2osOptions options, std::shared_ptr<Clock> clock)
    : Base("p2os"), options_(std::move(options)),
      clock_(std::move(clock)),
      connection_("base", options_.reconnect_period, MakeSteadyClock(),
                  {[this] { ConnectLink(); },
                   [this] {
                     std::lock_guard port(port_mutex_);
                     port_.reset();
                   }}) {
  options_.Check();
}

P2osBase::~P2osBase() { Close(); }

void P2osBase::Open() {
  if (!connection_.MarkOpen()) return;
  stop_requested_ = false;
  first_attempt_ = true;
  loop_.Start([this] { Step(); });  // connects at once, off the caller's thread
}

void P2osBase::Close() {
  if (!connection_.MarkClosed()) return;
  stop_requested_ = true;  // a connect attempt in progress gives up within a read slice
  loop_.Stop();
  {
    std::lock_guard port(port_mutex_);
    if (port_) {
      // Stop first, then close the servers (ROS p2os: STOP, ~200 ms, CLOSE).
      try {
        SendZeroMotion(*port_);
        std::this_thread::sleep_for(ToSteadyDuration(options_.close_delay));
        port_->Write(p2os::CommandPacket(p2os::kClose), kWriteTimeout);
      } catch (const DriverError& error) {
        Logger("base")->warn("could not stop the robot cleanly at close: {}", error.what());
      }
      port_.reset();
    }
  }
  connection_.Disconnect();
  std::lock_guard lock(state_mutex_);
  motion_ = Motion::kStopped;
}

// ---- link ---------------------------------------------------------------------------------

std::vector<p2os::Bytes> P2osBase::ReadPackets(SerialPort& port, Seconds timeout) {
  const auto deadline = Steady::now() + ToSteadyDuration(timeout);
  uint8_t buffer[512];
  while (!stop_requested_) {
    const Seconds left = std::chrono::duration_cast<Seconds>(deadline - Steady::now());
    const size_t n = port.Read(buffer, std::clamp(left, Seconds(0), kReadSlice));
    if (n > 0) {
      auto packets = receiver_.Feed(std::span<const uint8_t>(buffer, n));
      if (!packets.empty()) return packets;
    }
    if (Steady::now() >= deadline) break;
  }
  return {};
}

void P2osBase::SendZeroMotion(SerialPort& port) {
  // docs/hardware.md, P2OS: the robot resumes its last setpoints on the next packet after a watchdog
  // stop, so nothing may reach it before these.
  port.Write(p2os::CommandPacket(p2os::kStop), kWriteTimeout);
  port.Write(p2os::CommandPacket(p2os::kVel, 0), kWriteTimeout);
  port.Write(p2os::CommandPacket(p2os::kRVel, 0), kWriteTimeout);
}

p2os::RobotParams P2osBase::Handshake(SerialPort& port, std::string* name, Steady::time_point deadline) {
  int silent_attempts = 0;
  int attempt = 0;
  for (; attempt < options_.sync_attempts && !stop_requested_ && Steady::now() < deadline; ++attempt) {
    port.DiscardInput();
    receiver_.Reset();
    // Before every SYNC0: a robot that was deaf until now (a cut wire) and is still open takes
    // SYNC0 as a PULSE and would resume its last setpoint on it.
    if (attempt > 0) SendZeroMotion(port);
    bool restart = false;
    p2os::Bytes sync2_reply;
    for (uint8_t step = 0; step < 3 && !restart; ++step) {
      port.Write(p2os::CommandPacket(step), kWriteTimeout);
      const Seconds left = std::chrono::duration_cast<Seconds>(deadline - Steady::now());
      const auto packets = ReadPackets(port, std::clamp(left, Seconds(0), options_.sync_step_timeout));
      if (packets.empty()) {
        ++silent_attempts;
        Logger("base")->debug("no reply to SYNC{} (attempt {})", step, attempt + 1);
        restart = true;
        // ARIA sends CLOSE when the robot stays silent: it may be open and deaf to SYNCs.
        if (silent_attempts >= 2) port.Write(p2os::CommandPacket(p2os::kClose), kWriteTimeout);
        break;
      }
      const p2os::Bytes& reply = packets.front();
      if (reply[0] != step || (step < 2 && reply.size() != 1)) {
        // A SIP (or anything else) instead of the echo: still open from an earlier session.
        Logger("base")->info(
            "robot answered SYNC{} with packet type 0x{:02x}: still open from an earlier session; "
            "closing it and syncing again",
            step, reply[0]);
        port.Write(p2os::CommandPacket(p2os::kClose), kWriteTimeout);
        std::this_thread::sleep_for(std::chrono::milliseconds(100));
        restart = true;
        break;
      }
      if (step == 2) sync2_reply = reply;
    }
    if (restart) continue;
    // SYNC2's reply: three NUL-terminated strings, name, class, subclass.
    std::vector<std::string> strings(1);
    for (size_t i = 1; i < sync2_reply.size(); ++i) {
      if (sync2_reply[i] == 0) {
        strings.emplace_back();
      } else {
        strings.back().push_back(static_cast<char>(sync2_reply[i]));
      }
    }
    *name = strings.size() > 0 ? strings[0] : "";
    const std::string reported = strings.size() > 2 ? strings[2] : "";
    const std::string subclass = options_.subclass.empty() ? reported : options_.subclass;
    auto params = p2os::ParamsForSubclass(subclass);
    if (!params) {
      std::string known;
      for (const auto& s : p2os::KnownSubclasses()) known += (known.empty() ? "" : ", ") + s;
      throw DriverError("p2os", "robot reports subclass \"" + reported +
                                    "\", which has no known conversion factors (" + known +
                                    "); set [base] subclass to override");
    }
    if (!options_.subclass.empty() && !reported.empty() && p2os::ParamsForSubclass(reported) &&
        p2os::ParamsForSubclass(reported)->subclass != params->subclass) {
      Logger("base")->warn("robot reports subclass \"{}\" but config forces \"{}\"", reported,
                           options_.subclass);
    }
    return *params;
  }
  if (stop_requested_) throw DriverError("p2os", "connect to " + port.Path() + " interrupted by Close()");
  const std::string attempts = std::to_string(attempt) + " attempts";
  throw DriverError("p2os", "no SYNC handshake with the robot on " + port.Path() +
                                (Steady::now() >= deadline
                                     ? " within connect_timeout " + Format(options_.connect_timeout.count()) +
                                           " (" + attempts + ")"
                                     : " after " + attempts));
}

void P2osBase::ConnectLink() {
  const auto deadline = Steady::now() + ToSteadyDuration(options_.connect_timeout);
  auto port = OpenSerialPort(options_.serial);
  port->DiscardInput();
  SendZeroMotion(*port);
  std::string name;
  const p2os::RobotParams params = Handshake(*port, &name, deadline);
  port->Write(p2os::CommandPacket(p2os::kOpen), kWriteTimeout);
  port->Write(p2os::CommandPacket(p2os::kPulse), kWriteTimeout);
  if (options_.enable_motors) port->Write(p2os::CommandPacket(p2os::kEnable, 1), kWriteTimeout);
  {
    std::lock_guard lock(state_mutex_);
    params_ = params;
  }
  std::optional<p2os::Bytes> first_sip;
  const auto opened = Steady::now();
  const auto sip_deadline = std::min(deadline, Steady::now() + ToSteadyDuration(options_.sip_timeout));
  while (!first_sip && Steady::now() < sip_deadline && !stop_requested_) {
    const Seconds left = std::chrono::duration_cast<Seconds>(sip_deadline - Steady::now());
    for (p2os::Bytes& packet : ReadPackets(*port, std::max(left, Seconds(0)))) {
      if (p2os::IsStandardSip(packet)) first_sip = std::move(packet);
    }
  }
  if (!first_sip)
    throw DriverError("p2os",
                      "no SIP within " + Format(SecondsBetween(opened, sip_deadline)) + " after OPEN");
  const bool reconnect = connection_.ever_connected();
  {
    std::lock_guard port_lock(port_mutex_);
    port_ = std::move(port);
    last_write_time_ = Steady::now();
    std::lock_guard lock(state_mutex_);
    robot_name_ = name;
    motion_ = Motion::kStopped;  // whatever was commanded before the link went is forgotten
    vel_mm_s_ = rvel_deg_s_ = vel2_argument_ = 0;
    if (reconnect) odometry_.Rebase();  // the pose since Open continues where it was
  }
  write_failed_ = false;
  HandlePacket(*first_sip);
  Logger("base")->info("{} to \"{}\" ({}) on {}", reconnect ? "reconnected" : "connected", name,
                       params.subclass, options_.serial.path);
}

void P2osBase::DropLink(const std::string& reason) {
  connection_.Lost(reason);  // closes the port
  std::lock_guard lock(state_mutex_);
  motion_ = Motion::kStopped;  // never revive a setpoint from before the drop
  vel_mm_s_ = rvel_deg_s_ = vel2_argument_ = 0;
}

void P2osBase::HandlePacket(const p2os::Bytes& data) {
  if (!p2os::IsStandardSip(data)) return;  // config, encoder, AUX packets: not used
  std::lock_guard lock(state_mutex_);
  const auto sip = p2os::ParseStandardSip(data, *params_);
  if (!sip) {
    connection_.RecordError("short SIP (" + std::to_string(data.size()) + " bytes)");
    return;
  }
  odometry_.Update(*sip, *params_);
  state_.odometry = odometry_.PoseSinceStart();
  state_.linear_mps = p2os::LinearMmPerS(*sip) / 1000;
  state_.angular_radps = p2os::AngularRadPerS(*sip, *params_);
  state_.stalled = sip->left_stall || sip->right_stall;
  state_.motors_enabled = sip->motors_enabled;
  state_.battery_v = sip->battery_precise_v.value_or(sip->battery_v);
  state_.timestamp = clock_->Now();
  last_sip_ = sip;
  last_sip_time_ = Steady::now();
}

void P2osBase::WriteLocked(const p2os::Bytes& packet) {
  if (!port_) throw DriverError("p2os", "not connected");
  try {
    port_->Write(packet, kWriteTimeout);
  } catch (const DriverError&) {
    write_failed_ = true;  // the link thread owns the port and drops it
    throw;
  }
  last_write_time_ = Steady::now();
}

bool P2osBase::StopAfterInterruptionLocked() {
  if (!port_) throw DriverError("p2os", "not connected");
  const auto now = Steady::now();
  const double gap_s = SecondsBetween(last_write_time_, now);
  if (gap_s <= options_.max_send_gap.count()) return false;
  last_interruption_time_ = now;
  // We stalled (the process was stopped, the machine overloaded, the link thread held up): the
  // robot may have stopped on its watchdog and would resume the old setpoint on whatever we send.
  WriteLocked(p2os::CommandPacket(p2os::kStop));
  WriteLocked(p2os::CommandPacket(p2os::kVel, 0));
  WriteLocked(p2os::CommandPacket(p2os::kRVel, 0));
  bool was_moving = false;
  {
    std::lock_guard lock(state_mutex_);
    was_moving = motion_ != Motion::kStopped;
    motion_ = Motion::kStopped;
    vel_mm_s_ = rvel_deg_s_ = vel2_argument_ = 0;
  }
  const std::string message = "nothing sent to the robot for " + Format(gap_s) +
                              " (longer than max_send_gap " + Format(options_.max_send_gap.count()) +
                              "): stopped it" + (was_moving ? "; the setpoint from before is dropped" : "");
  Logger("base")->warn("{}", message);
  if (was_moving) connection_.RecordError(message);
  return true;
}

void P2osBase::SendSetpointLocked() {
  Motion motion;
  int vel = 0, rvel = 0, vel2 = 0;
  {
    std::lock_guard lock(state_mutex_);
    motion = motion_;
    vel = vel_mm_s_;
    rvel = rvel_deg_s_;
    vel2 = vel2_argument_;
  }
  // ARIA's state reflection: the motion command again, or PULSE when there is none.
  switch (motion) {
    case Motion::kStopped:
      WriteLocked(p2os::CommandPacket(p2os::kPulse));
      break;
    case Motion::kVelocity:
      WriteLocked(p2os::CommandPacket(p2os::kVel, vel));
      WriteLocked(p2os::CommandPacket(p2os::kRVel, rvel));
      break;
    case Motion::kWheels:
      WriteLocked(p2os::CommandPacket(p2os::kVel2, vel2));
      break;
  }
}

void P2osBase::KeepAlive() {
  std::lock_guard port(port_mutex_);
  if (Steady::now() - last_write_time_ < ToSteadyDuration(options_.keepalive_period)) return;
  if (StopAfterInterruptionLocked()) return;  // the zero motion was the keep-alive; no old setpoint
  SendSetpointLocked();
}

template <typename Update>
void P2osBase::Command(Update update) {
  std::lock_guard port(port_mutex_);
  {
    std::lock_guard lock(state_mutex_);
    if (!connection_.connected() || !port_)
      throw DriverError("p2os", "cannot drive: not connected (" + connection_.OutageReason() + ")");
  }
  try {
    StopAfterInterruptionLocked();  // zero motion first if we stalled; the new setpoint follows
    {
      std::lock_guard lock(state_mutex_);
      update();
    }
    SendSetpointLocked();
  } catch (const DriverError& error) {
    // The link went while we wrote (the link thread drops it): say what failed, as the check above.
    throw DriverError("p2os", std::string("cannot drive: ") + error.what());
  }
}

void P2osBase::Step() {
  if (!connection_.connected()) {
    // The first attempt at once (Open returned already); then one every reconnect_period.
    if (std::exchange(first_attempt_, false) || loop_.WaitFor(options_.reconnect_period))
      connection_.TryConnect();
    return;
  }
  try {
    for (const p2os::Bytes& packet : ReadPackets(*port_, kReadSlice)) HandlePacket(packet);
    if (write_failed_) throw DriverError("p2os", "write to " + options_.serial.path + " failed");
    // Our own stall (the process was stopped, the machine overloaded) comes before the robot's
    // silence: zero motion goes out first, and the SIPs we did not read while we did not run do
    // not make a lost link; the robot gets a full sip_timeout from now to be heard again.
    // A command thread may have sent the stop first (Command, Halt): the time of the last stop
    // after an interruption is kept under port_mutex_ either way.
    const auto interrupted_at = UnderLock(port_mutex_, [&] {
      StopAfterInterruptionLocked();
      return last_interruption_time_;
    });
    const auto last_sip = std::max(UnderLock(state_mutex_, [&] { return last_sip_time_; }), interrupted_at);
    const auto now = Steady::now();
    if (now - last_sip > ToSteadyDuration(options_.sip_timeout)) {
      throw DriverError("p2os", "no SIP for " + Format(SecondsBetween(last_sip, now)));
    }
    KeepAlive();
  } catch (const DriverError& error) {
    DropLink(error.what());
  }
}

// ---- commands -----------------------------------------------------------------------------

void P2osBase::SetVelocity(double linear_mps, double angular_radps) {
  if (!std::isfinite(linear_mps) || !std::isfinite(angular_radps)) {
    throw DriverError("p2os", "velocity setpoint is not a number");
  }
  const double linear = std::clamp(linear_mps, -options_.max_linear_mps, options_.max_linear_mps);
  const double angular = std::clamp(angular_radps, -options_.max_angular_radps, options_.max_angular_radps);
  Command([&] {
    motion_ = Motion::kVelocity;
    vel_mm_s_ = static_cast<int>(std::lround(linear * 1000));
    rvel_deg_s_ = static_cast<int>(std::lround(angular / kDegree));  // RVEL takes whole deg/s
  });
}

void P2osBase::SetWheelVelocities(double left_mps, double right_mps) {
  if (!std::isfinite(left_mps) || !std::isfinite(right_mps))
    throw DriverError("p2os", "wheel speed is not a number");
  Command([&] {
    const double divisor = params_->vel2_divisor_mm_s;
    const double limit = options_.max_linear_mps * 1000;
    const int left = static_cast<int>(std::lround(std::clamp(left_mps * 1000, -limit, limit) / divisor));
    const int right = static_cast<int>(std::lround(std::clamp(right_mps * 1000, -limit, limit) / divisor));
    motion_ = Motion::kWheels;
    vel2_argument_ = p2os::Vel2Argument(left, right);
  });
}

void P2osBase::Stop() { Halt(p2os::kStop); }

void P2osBase::EmergencyStop() { Halt(p2os::kEStop); }

void P2osBase::Halt(uint8_t command) {
  std::lock_guard port(port_mutex_);
  {
    std::lock_guard lock(state_mutex_);
    motion_ = Motion::kStopped;
    vel_mm_s_ = rvel_deg_s_ = vel2_argument_ = 0;
    // Nothing to stop when not connected: reconnecting starts with zero motion anyway.
    if (!connection_.connected() || !port_) return;
  }
  WriteLocked(p2os::CommandPacket(command));
  WriteLocked(p2os::CommandPacket(p2os::kVel, 0));
  WriteLocked(p2os::CommandPacket(p2os::kRVel, 0));
}

BaseState P2osBase::State() {
  std::lock_guard lock(state_mutex_);
  return state_;
}

DeviceHealth P2osBase::Health() const { return connection_.Health(); }

std::optional<p2os::RobotParams> P2osBase::Params() const { return LockedCopy(state_mutex_, params_); }

std::string P2osBase::RobotName() const { return LockedCopy(state_mutex_, robot_name_); }

std::optional<p2os::StandardSip> P2osBase::LastSip() const { return LockedCopy(state_mutex_, last_sip_); }

}  // namespace robotd::drivers
