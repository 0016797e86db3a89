#pragma once
// What a PTU-46 does with a command: registers, limits, trapezoidal motion in time, the
// immediate/slaved execution modes (I/S/A), halt and reset. No I/O and no threads: the
// simulator (ptu46_simulator.h) feeds it commands and the time.
//
// Defaults are the PTU-D46(-17.5) manual examples (docs/hardware.md, PTU-46): 185.1428 arc-s per
// position, pan +-3090, tilt -907..+604, speed 31..2902 pos/s, base 1000 pos/s, acceleration
// 2000 pos/s^2. The -70 variant's figures are unknown; tests set other values to prove the driver
// queries them instead of assuming these.
#include <string>
#include <string_view>

#include "core/clock.h"
#include "drivers/ptu46/ptu46_protocol.h"

namespace robotd::drivers::ptu46 {

struct AxisRegisters {
  double resolution_arcsec = 185.1428;  // PR/TR: arc-seconds per position (D46 manual p.9)
  long min_position = -3090;            // PN/TN (D46 manual p.10)
  long max_position = 3090;             // PX/TX
  long min_speed = 31;                  // PL/TL, positions/s (D46 manual p.17)
  long max_speed = 2902;                // PU/TU, positions/s
  long base_speed = 1000;               // PB/TB, positions/s (D46 default, manual p.16)
  long speed = 1000;                    // PS/TS at power-up, positions/s
  long acceleration = 2000;             // PA/TA, positions/s^2 (ARIA's D46 default)
};

struct Ptu46UnitOptions {
  AxisRegisters pan;
  AxisRegisters tilt = TiltDefaults();
  Seconds reset_duration{20};  // R: both axes to their limits and back (real units: 30-60 s allowed)
  bool calibrated = true;      // false: limits read 0 and moves fail with "Axis Error" until R
  bool echo = true;            // power-up echo state (drivers switch it off with ED)
  bool verbose = true;         // power-up feedback mode (drivers switch to terse with FT)
  std::string firmware = "Pan-Tilt Controller v2.14.0 (robotd simulator), (C)2024 robotd";

  // Throws std::invalid_argument naming the field (core/options_check.h).
  void Check() const;

  static AxisRegisters TiltDefaults() {
    AxisRegisters tilt;
    tilt.min_position = -907;
    tilt.max_position = 604;
    return tilt;
  }
};

class Ptu46UnitModel {
 public:
  enum class Completion {
    kNow,           // the reply goes out now
    kAfterMotion,   // "A": the reply waits until both axes stopped
    kAfterReset,    // "R": the reset tokens, then "*", over reset_duration
  };
  struct Response {
    std::string reply;  // "*", "* 12", "! Illegal argument" (no line end)
    Completion completion = Completion::kNow;
  };

  explicit Ptu46UnitModel(Ptu46UnitOptions options);

  // One command token without its delimiter, any case: "PP", "pp-1200", "FT".
  Response Execute(std::string_view command, Seconds now);
  // Moves the axes along their trapezoidal profiles up to `now`.
  void Advance(Seconds now);
  bool Moving(Seconds now);
  long Position(Axis axis, Seconds now);
  // Ends a reset started by "R": axes at 0, calibrated.
  void FinishReset(Seconds now);
  // Fault: a jammed axis stops where it is and does not move until freed.
  void SetJammed(Axis axis, bool jammed, Seconds now);

  bool echo() const { return echo_; }
  const Ptu46UnitOptions& options() const { return options_; }

 private:
  struct AxisState {
    AxisRegisters registers;
    double position = 0;  // positions (continuous; reported rounded)
    double velocity = 0;  // positions/s
    double target = 0;
    bool pending = false;  // slaved mode: a target waiting for "A"
    bool jammed = false;
    double pending_target = 0;
  };
  AxisState& State(Axis axis) { return axis == Axis::kPan ? pan_ : tilt_; }
  Response AxisCommand(Axis axis, std::string_view rest, bool has_value, long value, Seconds now);
  std::string Value(const std::string& verbose_text, const std::string& value) const;
  std::string Limits(Axis axis, long target) const;
  static void Step(AxisState& axis, double dt);

  Ptu46UnitOptions options_;
  AxisState pan_, tilt_;
  Seconds last_update_{0};
  bool echo_, verbose_, calibrated_;
  bool slaved_ = false;
  bool limits_enabled_ = true;
};

}  // namespace robotd::drivers::ptu46
