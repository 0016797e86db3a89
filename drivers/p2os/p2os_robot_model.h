#pragma once
// What a Pioneer 2-AT running P2OS does with client packets: the SYNC0/1/2 handshake, OPEN /
// CLOSE, motors disabled on every connect until ENABLE, VEL/RVEL/VEL2/STOP/ESTOP with
// acceleration limits, odometry integration, SIPs every sip_period, and the watchdog that stops
// the robot when no client packet came for `watchdog` -- and, as the manual warns, resumes the
// last setpoint on the next packet (P2OS manual; docs/hardware.md, P2OS). No I/O, no threads: the
// simulator (p2os_simulator.h) feeds it packets and the time.
#include <optional>
#include <string>
#include <vector>

#include "core/clock.h"
#include "drivers/base.h"
#include "drivers/p2os/p2os_packet.h"
#include "drivers/p2os/p2os_sip.h"

namespace robotd::drivers::p2os {

struct P2osRobotOptions {
  std::string name = "robotd-sim";  // SYNC2 strings
  std::string robot_class = "Pioneer";
  std::string subclass = "p2at8+";       // picks the conversion factors (docs/hardware.md, P2OS)
  Seconds sip_period{0.1};               // P2OS default SIP cycle
  Seconds watchdog{2.0};                 // P2OS default watchdog
  double acceleration_mm_s2 = 300;       // ARIA p2at.p TransAccel
  double rot_acceleration_deg_s2 = 100;  // ARIA p2at.p RotAccel
  double battery_v = 12.6;
  int sonar_count = 0;  // readings per SIP (0..16)
  double sonar_range_mm = 2000;
  bool arcos_fields = false;  // append battery x10, charge state, rotvel x10
  // Throws std::invalid_argument naming the field (core/options_check.h).
  void Check() const;
};

class P2osRobotModel {
 public:
  enum class Link { kWaitSync0, kWaitSync1, kWaitSync2, kConnected, kOpen };
  // The first packet after a watchdog stop, and what it left the robot doing: the tests' proof
  // that a driver never lets the robot resume an old setpoint.
  struct WatchdogWake {
    Seconds time{0};
    uint8_t command = 0;                           // the packet that woke it
    double setpoint_mm_s = 0, setpoint_rad_s = 0;  // after that packet
    bool resumed = false;  // a non-zero setpoint from before the stop is in force again
  };

  explicit P2osRobotModel(P2osRobotOptions options);

  // One client packet's data bytes; returns the data of the packets the robot answers with
  // (sync echoes; SIPs come from DueSip).
  std::vector<Bytes> Receive(std::span<const uint8_t> data, Seconds now);
  // Moves the robot up to `now`; trips the watchdog.
  void Advance(Seconds now);
  // The SIP due at `now`, if the servers are open and a period has passed.
  std::optional<Bytes> DueSip(Seconds now);

  // Faults and observation.
  void SetStall(bool left, bool right) { left_stall_ = left, right_stall_ = right; }
  void SetBumpers(uint8_t front, uint8_t rear) { front_bumpers_ = front, rear_bumpers_ = rear; }
  void SetBattery(double volts) { options_.battery_v = volts; }
  Link link() const { return link_; }
  bool motors_enabled() const { return motors_enabled_; }
  bool watchdog_tripped() const { return watchdog_tripped_; }
  const std::vector<WatchdogWake>& watchdog_wakes() const { return wakes_; }
  Pose2D pose_mm() const { return Pose2D{x_mm_, y_mm_, theta_rad_}; }  // x/y in mm
  double velocity_mm_s() const { return v_mm_s_; }
  double turn_rate_rad_s() const { return w_rad_s_; }
  double setpoint_mm_s() const { return setpoint_v_; }
  const RobotParams& params() const { return params_; }

 private:
  void Command(const DecodedCommand& command);
  Bytes BuildSip() const;

  P2osRobotOptions options_;
  RobotParams params_;
  Link link_ = Link::kWaitSync0;
  bool motors_enabled_ = false;
  bool watchdog_tripped_ = false;
  Seconds last_packet_{0};
  Seconds last_update_{0};
  Seconds next_sip_{0};
  double setpoint_v_ = 0, setpoint_w_ = 0;  // mm/s, rad/s
  double v_mm_s_ = 0, w_rad_s_ = 0;
  double x_mm_ = 0, y_mm_ = 0, theta_rad_ = 0;
  bool left_stall_ = false, right_stall_ = false;
  std::vector<WatchdogWake> wakes_;
  uint8_t front_bumpers_ = 0, rear_bumpers_ = 0;
};

}  // namespace robotd::drivers::p2os
