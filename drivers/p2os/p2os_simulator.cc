#include "drivers/p2os/p2os_simulator.h"

#include <numbers>

#include "core/locked_copy.h"
#include "core/logging.h"
#include "core/options_check.h"

namespace robotd::drivers::p2os {
namespace {
constexpr Seconds kPollInterval{0.002};
}

void P2osSimulatorOptions::Check() const { robot.Check(); }

P2osSimulator::P2osSimulator(P2osSimulatorOptions options, std::shared_ptr<Clock> clock)
    : options_(std::move(options)),
      clock_(std::move(clock)),
      pty_(options_.link_path),
      robot_(options_.robot),
      random_(options_.seed) {
  options_.Check();
  loop_.Start([this] { Serve(); });
}

P2osSimulator::~P2osSimulator() { loop_.Stop(); }

std::string P2osSimulator::Path() const {
  return UnderLock(mutex_, [&] { return pty_.Path(); });
}

void P2osSimulator::Unplug() {
  std::lock_guard lock(mutex_);
  pty_.Hangup();
  receiver_.Reset();
}

void P2osSimulator::Plug() {
  std::lock_guard lock(mutex_);
  if (!pty_.IsOpen()) pty_.Reopen();
}

void P2osSimulator::SetSilent(bool silent) {
  std::lock_guard lock(mutex_);
  silent_ = silent;
}

void P2osSimulator::SetDeaf(bool deaf) {
  std::lock_guard lock(mutex_);
  deaf_ = deaf;
  receiver_.Reset();
}

void P2osSimulator::CorruptNext(int packets) {
  std::lock_guard lock(mutex_);
  corrupt_ += packets;
}

void P2osSimulator::InjectGarbage(size_t bytes) {
  std::lock_guard lock(mutex_);
  std::uniform_int_distribution<int> byte(0, 255);
  Bytes noise(bytes);
  for (uint8_t& b : noise) b = static_cast<uint8_t>(byte(random_));
  if (!silent_) pty_.Write(noise);
}

void P2osSimulator::SetStall(bool left, bool right) {
  std::lock_guard lock(mutex_);
  robot_.SetStall(left, right);
}

void P2osSimulator::SetBumpers(uint8_t front, uint8_t rear) {
  std::lock_guard lock(mutex_);
  robot_.SetBumpers(front, rear);
}

void P2osSimulator::SetBattery(double volts) {
  std::lock_guard lock(mutex_);
  robot_.SetBattery(volts);
}

std::vector<P2osSimulator::Received> P2osSimulator::ReceivedPackets() const {
  return LockedCopy(mutex_, received_);
}

P2osRobotModel::Link P2osSimulator::LinkState() const {
  return UnderLock(mutex_, [&] { return robot_.link(); });
}

bool P2osSimulator::MotorsEnabled() const {
  return UnderLock(mutex_, [&] { return robot_.motors_enabled(); });
}

bool P2osSimulator::WatchdogTripped() const {
  return UnderLock(mutex_, [&] { return robot_.watchdog_tripped(); });
}

std::vector<P2osRobotModel::WatchdogWake> P2osSimulator::WatchdogWakes() const {
  return UnderLock(mutex_, [&] { return robot_.watchdog_wakes(); });
}

Pose2D P2osSimulator::PoseMm() const {
  return UnderLock(mutex_, [&] { return robot_.pose_mm(); });
}

double P2osSimulator::VelocityMmPerS() const {
  return UnderLock(mutex_, [&] { return robot_.velocity_mm_s(); });
}

double P2osSimulator::SetpointMmPerS() const {
  return UnderLock(mutex_, [&] { return robot_.setpoint_mm_s(); });
}

void P2osSimulator::Send(const Bytes& data) {
  if (silent_) return;
  Bytes packet = Frame(data);
  if (corrupt_ > 0) {
    --corrupt_;
    packet.back() ^= 0x5A;
  }
  pty_.Write(packet);
}

void P2osSimulator::Serve() {
  uint8_t buffer[512];
  // Never wait while holding the lock: fault injection and observation from other threads
  // must get it promptly (std::mutex is not fair).
  std::this_thread::sleep_for(kPollInterval);
  std::unique_lock lock(mutex_);
  if (!pty_.IsOpen()) {
    robot_.Advance(clock_->Now());  // the robot runs on while its cable is out (the watchdog stops it)
    return;
  }
  const size_t n = pty_.Read(buffer, Seconds(0));
  const Seconds now = clock_->Now();
  for (const Bytes& packet : receiver_.Feed(std::span<const uint8_t>(buffer, deaf_ ? 0 : n))) {
    if (auto command = DecodeCommand(packet)) received_.push_back(Received{now, *command, robot_.link()});
    for (const Bytes& reply : robot_.Receive(packet, now)) Send(reply);
  }
  const auto& wakes = robot_.watchdog_wakes();
  for (; wakes_logged_ < wakes.size(); ++wakes_logged_) {
    const auto& wake = wakes[wakes_logged_];
    Logger("p2os-sim")
        ->log(wake.resumed ? spdlog::level::warn : spdlog::level::info,
              "watchdog wake-up by command {}: setpoint {:.0f} mm/s, {:.1f} deg/s{}", wake.command,
              wake.setpoint_mm_s, wake.setpoint_rad_s * 180 / std::numbers::pi,
              wake.resumed ? " -- RESUMED the setpoint from before the stop" : "");
  }
  if (auto sip = robot_.DueSip(now)) Send(*sip);
}

}  // namespace robotd::drivers::p2os
