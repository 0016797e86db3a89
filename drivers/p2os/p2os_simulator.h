#pragma once
// A Pioneer 2-AT on the far side of a pseudo-terminal: a thread splits the driver's bytes into
// packets (checksums verified, bad ones dropped as P2OS does), runs them through
// P2osRobotModel and writes the echoes and the SIP stream back. Faults are injected from any
// thread. Used by the driver's tests and the robotd-device-sim tool.
#include <atomic>
#include <memory>
#include <mutex>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "core/clock.h"
#include "core/loop_thread.h"
#include "drivers/p2os/p2os_robot_model.h"
#include "drivers/serial/pseudo_terminal.h"

namespace robotd::drivers::p2os {

struct P2osSimulatorOptions {
  P2osRobotOptions robot;
  std::string link_path;  // stable path of the pty (a symlink); "" = the /dev/pts/N name
  uint32_t seed = 1;      // for garbage bytes
  // Throws std::invalid_argument naming the field (core/options_check.h).
  void Check() const;
};

class P2osSimulator {
 public:
  // One packet as the robot received it, for tests that check what the driver sent when.
  struct Received {
    Seconds time{0};
    DecodedCommand command;
    P2osRobotModel::Link link_before;  // the robot's connection state when it arrived
  };

  P2osSimulator(P2osSimulatorOptions options, std::shared_ptr<Clock> clock);
  ~P2osSimulator();
  P2osSimulator(const P2osSimulator&) = delete;
  P2osSimulator& operator=(const P2osSimulator&) = delete;

  std::string Path() const;

  // Faults.
  void Unplug();                     // the pty goes away (cable pulled); the robot keeps its state
  void Plug();                       // a new pty under the same link path
  void SetSilent(bool silent);       // sends nothing (received packets still act)
  void SetDeaf(bool deaf);           // drops every received byte (a broken transmit wire)
  void CorruptNext(int packets);     // the next packets go out with a wrong checksum
  void InjectGarbage(size_t bytes);  // noise bytes in the outgoing stream, now
  void SetStall(bool left, bool right);
  void SetBumpers(uint8_t front, uint8_t rear);
  void SetBattery(double volts);

  // Observation.
  std::vector<Received> ReceivedPackets() const;
  P2osRobotModel::Link LinkState() const;
  bool MotorsEnabled() const;
  bool WatchdogTripped() const;
  // Every wake-up from a watchdog stop (logged as it happens); `resumed` marks the dangerous ones.
  std::vector<P2osRobotModel::WatchdogWake> WatchdogWakes() const;
  Pose2D PoseMm() const;  // x/y in mm, as the robot integrated it
  double VelocityMmPerS() const;
  double SetpointMmPerS() const;

 private:
  void Serve();
  void Send(const Bytes& data);

  P2osSimulatorOptions options_;
  std::shared_ptr<Clock> clock_;
  mutable std::mutex mutex_;
  PseudoTerminal pty_;
  P2osRobotModel robot_;
  PacketReceiver receiver_;
  std::mt19937 random_;
  std::vector<Received> received_;
  bool silent_ = false;
  bool deaf_ = false;
  size_t wakes_logged_ = 0;
  int corrupt_ = 0;
  LoopThread loop_{"p2os-sim"};
};

}  // namespace robotd::drivers::p2os
