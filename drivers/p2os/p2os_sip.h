#pragma once
// The standard SIP (server information packet) a Pioneer sends every 100 ms while open, the
// robot parameters that convert its units, and odometry from its wrapping position counters.
// Field order: ARIA ArRobot::processMotorPacket, matching the P2OS manual appendix
// (docs/hardware.md, P2OS); conversion factors: ARIA params/p2at*.p (docs/hardware.md, P2OS).
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "drivers/base.h"

namespace robotd::drivers::p2os {

struct RobotParams {
  std::string subclass;                 // as the robot named itself in SYNC2 (p2at, p2at8, p2at8+)
  double angle_conv_rad = 0.001534;     // heading units (2 pi / 4096)
  double dist_conv_mm = 1.32;           // mm per position tick; 0.465 for p2at8+
  double vel_conv = 1.0;                // wheel speed units -> mm/s
  double range_conv_mm = 0.268;         // sonar units -> mm; 1.0 for p2at8, p2at8+
  double diff_conv = 0.0034;            // (R - L) / 2 * diff_conv = turn rate, rad/s
  double vel2_divisor_mm_s = 20;        // VEL2 wheel units
  double max_velocity_mm_s = 1200;      // robot's own top speed
  double max_rot_velocity_deg_s = 300;
};

// Case-insensitive: "p2at", "p2at8", "p2at8+". nullopt for others.
std::optional<RobotParams> ParamsForSubclass(std::string_view subclass);
const std::vector<std::string>& KnownSubclasses();

struct SonarReading {
  int number = 0;
  double range_mm = 0;
};

struct StandardSip {
  uint8_t type = 0;               // 0x3S; ARIA: 0x32 stopped, 0x33 moving (UNCERTAIN)
  uint16_t x_ticks = 0;           // 15 bits, wraps at 0x8000
  uint16_t y_ticks = 0;
  int16_t heading_units = 0;      // x angle_conv_rad
  double left_mm_s = 0, right_mm_s = 0;
  double battery_v = 0;
  bool left_stall = false, right_stall = false;
  uint8_t front_bumpers = 0, rear_bumpers = 0;  // bit i = bumper i (7 each)
  double control_rad = 0;         // heading setpoint
  uint16_t flags = 0;
  bool motors_enabled = false;    // flags bit 0
  int compass_deg = 0;            // 2-degree units on the wire
  std::vector<SonarReading> sonars;
  // Present on most firmware (P2OS "timer"/grip state, analog, digital in/out).
  std::optional<uint16_t> grip_state;
  std::optional<uint8_t> analog, digital_in, digital_out;
  // Newer ARCOS trailing fields, only when the packet carries them.
  std::optional<double> battery_precise_v;   // battery x 10 as uint16
  std::optional<uint8_t> charge_state;
  std::optional<double> rot_vel_deg_s;       // rotvel x 10 as int16
};

// Standard SIP types: 0x30..0x3F (ARIA accepts 0x32/0x33, ROS p2os 0x30..0x34; the nibble's
// meaning differs between manuals).
bool IsStandardSip(std::span<const uint8_t> data);
// Parses a standard SIP's data bytes (type byte first). nullopt when it is too short for its
// mandatory fields (through the sonar readings).
std::optional<StandardSip> ParseStandardSip(std::span<const uint8_t> data, const RobotParams& params);

// Forward speed (mm/s) and turn rate (rad/s) a SIP reports. The turn rate is the ARCOS rotvel
// field when present, else (R - L) / 2 * DiffConvFactor (ARIA).
double LinearMmPerS(const StandardSip& sip);
double AngularRadPerS(const StandardSip& sip, const RobotParams& params);

// Dead reckoning since the first SIP, from the robot's own (wrapping) x/y/heading counters.
// Deltas between SIPs are unwrapped by +-0x8000 when larger than half the 15-bit range (ARIA
// unwraps beyond 0x1000; both are far above what a Pioneer covers in 100 ms).
class SipOdometry {
 public:
  void Update(const StandardSip& sip, const RobotParams& params);
  // The next SIP becomes a new anchor, continuing from the current pose (after a reconnect the
  // robot's counters may have been reset; the pose since Open must not jump).
  void Rebase() { rebase_ = true; }
  bool HasPose() const { return started_; }
  Pose2D PoseSinceStart() const { return pose_; }

 private:
  bool started_ = false;
  bool rebase_ = false;
  uint16_t last_x_ = 0, last_y_ = 0;
  double last_heading_rad_ = 0;
  Pose2D pose_;
};

}  // namespace robotd::drivers::p2os
