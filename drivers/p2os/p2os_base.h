#pragma once
// The Pioneer 2-AT base over P2OS/ARCOS (docs/hardware.md, P2OS).
//
// Connecting: zero motion first (STOP, VEL 0, RVEL 0: a robot still open from an earlier
// session, or whose link dropped, resumes its last setpoint on the next packet it receives, and
// SYNC0 is the same bytes as PULSE), then SYNC0/1/2, each sent after the previous echo, with
// retries; a non-sync packet during the sync means the robot is still open, so CLOSE, flush and
// start over. SYNC2's reply names the subclass, which picks the conversion factors (p2at,
// p2at8, p2at8+). Then OPEN, PULSE, and ENABLE 1 (the motors are disabled after every connect).
//
// While connected a thread reads the SIP stream (pose, speeds, battery, stall/bumpers, motors)
// and sends the current setpoint again, or a PULSE when stopped, at least every
// keepalive_period (< 500 ms; ARIA's state reflection refreshes every 500 ms; the watchdog stops
// the robot after 2 s). No SIP for sip_timeout means the link is lost: the setpoint is
// forgotten, Health() says so, and reconnecting starts with zero motion again. Close() and the
// destructor stop the robot (STOP, VEL 0, RVEL 0) and then CLOSE.
//
// Open() never throws for a missing or silent robot: it reports in Health() and keeps trying
// every reconnect_period (drivers/reconnecting_device.h). Thread-safe.
#include <atomic>
#include <memory>
#include <mutex>
#include <optional>
#include <string>

#include "core/config_reader.h"
#include "core/loop_thread.h"
#include "drivers/base.h"
#include "drivers/p2os/p2os_packet.h"
#include "drivers/p2os/p2os_sip.h"
#include "drivers/reconnecting_device.h"
#include "drivers/serial/serial_port.h"

namespace robotd::drivers {

struct P2osOptions {
  SerialPortOptions serial;          // 9600 8N1 (P2OS default; docs/hardware.md, P2OS)
  std::string subclass;              // "" = as the robot reports it in SYNC2; else forces p2at/p2at8/p2at8+
  Seconds sync_step_timeout{1.0};    // wait for each SYNC echo (ARIA: up to 1 s per step)
  int sync_attempts = 4;             // handshakes per connect attempt (ROS p2os: 3 per baud)
  Seconds keepalive_period{0.25};    // setpoint or PULSE at least this often (must stay < 0.5 s)
  Seconds sip_timeout{1.0};          // no SIP this long = link lost (SIPs come every 100 ms)
  Seconds reconnect_period{1.0};     // retry interval while the robot is gone
  Seconds close_delay{0.2};          // between STOP and CLOSE at shutdown (ROS p2os)
  bool enable_motors = true;         // send ENABLE 1 after OPEN
  double max_linear_mps = 0.5;       // ROS p2os default limits; the robot's own: 1.2 m/s
  double max_angular_radps = 1.745;  // 100 deg/s (ROS p2os); the robot's own: 300 deg/s
  // Throws std::invalid_argument naming the field (core/options_check.h).
  void Check() const;
};

// Reads [base] with driver = "p2os" (docs/hardware.md lists the keys).
P2osOptions ReadP2osOptions(ConfigSection section);

class P2osBase final : public Base {
 public:
  P2osBase(P2osOptions options, std::shared_ptr<Clock> clock);
  ~P2osBase() override;

  void Open() override;
  void Close() override;
  // Clamped to max_linear_mps / max_angular_radps; sent now (VEL mm/s, RVEL deg/s) and kept
  // alive. Throws DriverError when not connected.
  void SetVelocity(double linear_mps, double angular_radps) override;
  void Stop() override;
  BaseState State() override;
  DeviceHealth Health() const override;

  // Per-wheel speeds through VEL2 (units of Vel2Divisor, 20 mm/s for the 2-AT).
  void SetWheelVelocities(double left_mps, double right_mps);
  // ESTOP: stops at once, ignoring the deceleration.
  void EmergencyStop();
  // What the robot said at the last connect.
  std::optional<p2os::RobotParams> Params() const;
  std::string RobotName() const;
  // The last standard SIP, for status (sonars, bumpers, raw flags).
  std::optional<p2os::StandardSip> LastSip() const;

 private:
  enum class Motion { kStopped, kVelocity, kWheels };

  void Step();  // one step of the link loop
  bool Connect();
  void ConnectLink();  // the ReconnectingDevice's connect callback (link loop or Open)
  p2os::RobotParams Handshake(SerialPort& port, std::string* name);
  void SendZeroMotion(SerialPort& port);
  void SendSetpoint();
  void Send(const p2os::Bytes& packet);
  void DropLink(const std::string& reason);
  void HandlePacket(const p2os::Bytes& data);
  // Packets that arrive within `timeout` (returns early with the first batch); stops waiting
  // when Close() is called.
  std::vector<p2os::Bytes> ReadPackets(SerialPort& port, Seconds timeout);

  const P2osOptions options_;
  const std::shared_ptr<Clock> clock_;

  // The port: replaced only by the link thread (under port_mutex_), written by any thread under
  // port_mutex_, read only by the link thread.
  std::mutex port_mutex_;
  std::unique_ptr<SerialPort> port_;

  // When to reconnect, and the health `status` shows.
  ReconnectingDevice connection_;

  mutable std::mutex state_mutex_;
  std::optional<p2os::RobotParams> params_;
  std::string robot_name_;
  Motion motion_ = Motion::kStopped;
  int vel_mm_s_ = 0, rvel_deg_s_ = 0, vel2_argument_ = 0;
  BaseState state_;
  std::optional<p2os::StandardSip> last_sip_;
  p2os::SipOdometry odometry_;
  std::chrono::steady_clock::time_point last_sip_time_{}, last_send_time_{};
  p2os::PacketReceiver receiver_;  // used by whoever runs Connect/Run (never two at once)
  std::atomic<bool> stop_requested_{false};
  std::atomic<bool> write_failed_{false};  // a caller's write failed; the link thread drops the link
  LoopThread loop_{"base"};
};

}  // namespace robotd::drivers
