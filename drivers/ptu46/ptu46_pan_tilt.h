#pragma once
// The Directed Perception PTU-46(-70) pan-tilt unit over its RS-232 ASCII protocol.
//
// Open() runs the init sequence of the ROS/Player drivers (docs/hardware.md, PTU-46): terse feedback (FT),
// echo off (ED), independent position control (CI), immediate execution (I); then it queries
// resolution (PR/TR), position limits (PN/PX/TN/TX), speed bounds (PL/PU/TL/TU) and acceleration
// (PA/TA) -- never assumed, since the -70's resolution differs from the -17.5's -- and sets the
// configured speed (PS/TS) and, if configured, acceleration (PA/TA) once, because changing them
// makes the firmware rebuild its ramp tables for seconds. A unit whose limits read as empty (not
// calibrated) is reset (R) first when allowed.
//
// A silent or vanished port is detected by reply timeouts (and by an idle keep-alive query),
// reported in Health(), and a supervisor thread reconnects every reconnect_period, re-running the
// whole init sequence and re-querying everything (drivers/reconnecting_device.h). Open() returns at
// once and never throws for a missing or silent unit: the supervisor thread makes the first attempt
// (its init sequence bounded by connect_timeout; a reset it needs by reset_timeout), reports in
// Health() and keeps trying, so the daemon runs without it. Close() interrupts an attempt (or a
// reset) in progress within ~50 ms.
//
// Thread-safe. Angles are radians in the PanTiltPose frame (pan positive to the left, tilt
// positive up); the unit's own sign convention is not documented, hence invert_pan/invert_tilt.
#include <atomic>
#include <chrono>
#include <memory>
#include <mutex>
#include <optional>
#include <string>

#include "core/config_reader.h"
#include "core/loop_thread.h"
#include "drivers/pan_tilt.h"
#include "drivers/ptu46/ptu46_errors.h"
#include "drivers/ptu46/ptu46_protocol.h"
#include "drivers/reconnecting_device.h"
#include "drivers/serial/serial_port.h"

namespace robotd::drivers {
namespace ptu46::internal {
class Ptu46Link;
}

struct Ptu46Options {
  SerialPortOptions serial;           // 9600 8N1, no handshake (D46 manual p.26)
  Seconds reply_timeout{1.0};         // per command; MRPT ~1 s, flir_ptu 4 s (docs/hardware.md, PTU-46)
  int timeout_retries = 1;            // re-sends after a timed-out reply before the link counts as lost
  Seconds connect_timeout{3.0};       // bound on one connect attempt's init sequence (a reset: reset_timeout)
  Seconds settings_timeout{10.0};     // PA: the firmware rebuilds ramp tables "several seconds" (manual p.16)
  Seconds reset_timeout{60.0};        // R: flir_ptu allows 30 s, the INDI E-series driver 60 s
  Seconds reconnect_period{1.0};      // retry interval while the unit is gone (camera1394 uses 1 Hz)
  Seconds keepalive_period{1.0};      // idle position query that notices a silent unit
  Seconds await_poll_period{0.05};    // position polling while awaiting a move (~25-50 ms per query at 9600)
  double pan_speed_rad_s = 0.349;     // 20 deg/s, clamped into the unit's PL..PU
  double tilt_speed_rad_s = 0.349;    // 20 deg/s, clamped into TL..TU
  double acceleration_rad_s2 = 0;     // 0 keeps the unit's PA/TA
  bool reset_if_uncalibrated = true;  // send R when PN..PX or TN..TX read as empty
  bool invert_pan = false;            // unit's positive pan is to the right (flir_ptu defaults to inverting)
  bool invert_tilt = false;           // unit's positive tilt is down
  double completion_time_factor = 1.5;  // a move may take this many times its trapezoid time...
  Seconds completion_time_slack{1.0};   // ...plus this, before it counts as stuck
  // Throws std::invalid_argument naming the field (core/options_check.h).
  void Check() const;
};

// Reads [ptu] with driver = "ptu46": port, baud, serial_backend, reply_timeout_s, ...
// (docs/hardware.md lists every key).
Ptu46Options ReadPtu46Options(ConfigSection section);

// What the unit reported at the last (re)connect, in its own units.
struct Ptu46UnitInfo {
  double pan_resolution_arcsec = 0, tilt_resolution_arcsec = 0;  // PR, TR
  long pan_min = 0, pan_max = 0, tilt_min = 0, tilt_max = 0;     // PN, PX, TN, TX (positions)
  long pan_speed_min = 0, pan_speed_max = 0;                     // PL, PU (positions/s)
  long tilt_speed_min = 0, tilt_speed_max = 0;                   // TL, TU
  long pan_acceleration = 0, tilt_acceleration = 0;              // PA, TA (positions/s^2)
  long pan_speed = 0, tilt_speed = 0;                            // PS, TS as set at init
  std::string firmware;                                          // V
};

class Ptu46PanTilt final : public PanTilt {
 public:
  explicit Ptu46PanTilt(Ptu46Options options);
  ~Ptu46PanTilt() override;

  void Open() override;
  void Close() override;
  PanTiltLimits Limits() const override;
  void MoveTo(PanTiltPose target) override;
  bool AwaitCompletion(Seconds timeout) override;
  PanTiltPose Position() override;
  void Halt() override;
  DeviceHealth Health() const override;

  // A move relative to the last commanded target (limit-checked like MoveTo).
  void MoveBy(PanTiltPose delta);
  // Recalibration (R): both axes run to their limits and back to 0; blocks up to reset_timeout.
  void Reset();
  // The unit's "V" banner from the last (re)connect; empty while never connected.
  std::string FirmwareVersion() const;
  std::optional<Ptu46UnitInfo> UnitInfo() const;

 private:
  using Link = ptu46::internal::Ptu46Link;
  struct Positions {
    long pan = 0, tilt = 0;
    bool operator==(const Positions&) const = default;
  };
  using Steady = std::chrono::steady_clock;

  bool TryConnect();
  void ConnectLink();  // the ReconnectingDevice's connect callback, under io_mutex_
  Ptu46UnitInfo Initialize(Link& link);
  Ptu46UnitInfo QueryUnit(Link& link);
  std::string Command(Link& link, const std::string& command, Seconds timeout);
  long QueryInteger(Link& link, const std::string& query);
  Positions QueryPositions(Link& link);
  void ResetUnit(Link& link);
  // Runs `action` on the link under the I/O lock; a link failure drops the link (reconnect later).
  template <typename Action>
  auto WithLink(const std::string& what, Action action);
  void DropLink(const std::string& reason);
  void RecordError(const std::string& message);
  void OnLimitHit(ptu46::Axis axis);
  void Supervise();  // one step of the supervisor loop
  long ToPositions(double angle_rad, ptu46::Axis axis) const;
  double ToRadians(long positions, ptu46::Axis axis) const;
  Positions CheckedTarget(PanTiltPose target) const;
  void StartMove(Link& link, Positions target);
  Seconds TrapezoidTime(long distance, long speed, long acceleration) const;

  const Ptu46Options options_;

  // I/O: one command at a time. While a reset runs (up to a minute) other callers fail fast
  // instead of queueing behind it.
  std::mutex io_mutex_;
  std::unique_ptr<Link> link_;  // guarded by io_mutex_
  std::atomic<bool> resetting_{false};
  std::atomic<bool> closing_{false};  // Close(): interrupts the command waiting for its reply
  std::optional<Steady::time_point> connect_deadline_;  // during a connect attempt; guarded by io_mutex_
  bool first_attempt_ = false;                          // supervisor thread (set by Open before it starts)
  // When to reconnect, and the health `status` shows; its callbacks run under io_mutex_.
  ReconnectingDevice connection_;

  // State: short critical sections, never held during I/O.
  mutable std::mutex state_mutex_;
  std::optional<Ptu46UnitInfo> info_;
  Positions target_;                       // last commanded target (unit positions)
  Positions last_known_;                   // the positions the unit last reported
  Steady::time_point move_nominal_end_{};  // when the last move should be done at the set speeds
  Steady::time_point move_deadline_{};     // after which it counts as stuck
  bool halted_ = false;
  bool limit_hit_in_move_ = false;
  std::string limit_hit_axis_;
  Steady::time_point last_io_{};
  LoopThread supervisor_{"ptu"};
};

}  // namespace robotd::drivers
