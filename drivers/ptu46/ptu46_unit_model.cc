#include "drivers/ptu46/ptu46_unit_model.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>

#include "core/options_check.h"
#include "core/text_case.h"

namespace robotd::drivers::ptu46 {
namespace {

std::string Upper(std::string_view text) { return ToUpperAscii(text); }

std::string Capitalized(Axis axis) { return axis == Axis::kPan ? "Pan" : "Tilt"; }

std::string FormatArcsec(double value) {
  char text[32];
  std::snprintf(text, sizeof text, "%.4f", value);
  return text;
}

constexpr double kStepSeconds = 0.001;  // integration step of the motion profile

}  // namespace

void Ptu46UnitOptions::Check() const {
  const OptionsCheck check("Ptu46UnitOptions");
  for (const auto& [name, axis] :
       {std::pair<const char*, const AxisRegisters&>{"pan", pan}, {"tilt", tilt}}) {
    const std::string field = name;
    check.Positive(field + ".resolution_arcsec", axis.resolution_arcsec)
        .That(axis.min_position < axis.max_position, field + ".max_position",
              "must be above min_position " + std::to_string(axis.min_position) + ", got " +
                  std::to_string(axis.max_position))
        .Positive(field + ".min_speed", static_cast<double>(axis.min_speed))
        .AtLeast(field + ".max_speed", static_cast<double>(axis.max_speed),
                 static_cast<double>(axis.min_speed))
        .Positive(field + ".acceleration", static_cast<double>(axis.acceleration));
  }
  check.AtLeast("reset_duration", reset_duration.count(), 0);
}

Ptu46UnitModel::Ptu46UnitModel(Ptu46UnitOptions options)
    : options_(std::move(options)),
      echo_(options_.echo),
      verbose_(options_.verbose),
      calibrated_(options_.calibrated) {
  options_.Check();
  pan_.registers = options_.pan;
  tilt_.registers = options_.tilt;
}

void Ptu46UnitModel::Step(AxisState& axis, double dt) {
  if (axis.jammed) {
    axis.velocity = 0;
    return;
  }
  const double a = std::max(1.0, static_cast<double>(axis.registers.acceleration));
  const double speed = static_cast<double>(axis.registers.speed);
  const double distance = axis.target - axis.position;
  if (std::abs(distance) < 0.5 && std::abs(axis.velocity) <= a * dt) {
    axis.position = axis.target;
    axis.velocity = 0;
    return;
  }
  // Trapezoidal profile (D46 manual p.16: deceleration equals acceleration): the fastest speed
  // from which the axis can still stop at the target, capped by the set speed.
  const double wanted = std::copysign(std::min(speed, std::sqrt(2 * a * std::abs(distance))), distance);
  axis.velocity += std::clamp(wanted - axis.velocity, -a * dt, a * dt);
  axis.position += axis.velocity * dt;
  if ((axis.target - axis.position) * distance <= 0) {
    axis.position = axis.target;
    axis.velocity = 0;
  }
}

void Ptu46UnitModel::Advance(Seconds now) {
  while (last_update_ + Seconds(kStepSeconds) <= now) {
    Step(pan_, kStepSeconds);
    Step(tilt_, kStepSeconds);
    last_update_ += Seconds(kStepSeconds);
  }
}

bool Ptu46UnitModel::Moving(Seconds now) {
  Advance(now);
  return pan_.position != pan_.target || tilt_.position != tilt_.target;
}

long Ptu46UnitModel::Position(Axis axis, Seconds now) {
  Advance(now);
  return std::lround(State(axis).position);
}

void Ptu46UnitModel::SetJammed(Axis axis, bool jammed, Seconds now) {
  Advance(now);
  State(axis).jammed = jammed;
}

void Ptu46UnitModel::FinishReset(Seconds now) {
  Advance(now);
  for (AxisState* axis : {&pan_, &tilt_}) {
    axis->position = axis->target = axis->velocity = 0;
    axis->pending = false;
  }
  calibrated_ = true;
}

std::string Ptu46UnitModel::Value(const std::string& verbose_text, const std::string& value) const {
  return verbose_ ? "* " + verbose_text : "* " + value;
}

std::string Ptu46UnitModel::Limits(Axis axis, long target) const {
  const AxisRegisters& r = axis == Axis::kPan ? pan_.registers : tilt_.registers;
  if (!limits_enabled_) return "";
  if (target > r.max_position) {
    return "! Maximum allowable " + Capitalized(axis) + " position is " + std::to_string(r.max_position);
  }
  if (target < r.min_position) {
    return "! Minimum allowable " + Capitalized(axis) + " position is " + std::to_string(r.min_position);
  }
  return "";
}

Ptu46UnitModel::Response Ptu46UnitModel::Execute(std::string_view command, Seconds now) {
  Advance(now);
  const std::string token = Upper(command);
  size_t letters = 0;
  while (letters < token.size() && std::isalpha(static_cast<unsigned char>(token[letters]))) ++letters;
  const std::string name = token.substr(0, letters);
  const std::string argument = token.substr(letters);
  long value = 0;
  const bool has_value = !argument.empty();
  if (has_value) {
    const char* begin = argument.data() + (argument.front() == '+' ? 1 : 0);
    const auto result = std::from_chars(begin, argument.data() + argument.size(), value);
    if (result.ec != std::errc() || result.ptr != argument.data() + argument.size()) {
      return {"! Illegal argument"};
    }
  }
  if (!name.empty() && (name[0] == 'P' || name[0] == 'T') && name.size() == 2 &&
      std::string_view("PORNXSABUL").find(name[1]) != std::string_view::npos) {
    return AxisCommand(name[0] == 'P' ? Axis::kPan : Axis::kTilt, name.substr(1), has_value, value, now);
  }
  if (has_value) return {"! Illegal argument"};
  if (name == "FT") { verbose_ = false; return {"*"}; }
  if (name == "FV") { verbose_ = true; return {"*"}; }
  if (name == "F") return {verbose_ ? "* ASCII verbose mode" : "* ASCII terse mode"};
  if (name == "EE") { echo_ = true; return {"*"}; }
  if (name == "ED") { echo_ = false; return {"*"}; }
  if (name == "E") return {echo_ ? "* Echoing ON" : "* Echoing OFF"};
  if (name == "CI") return {"*"};
  if (name == "C") return {"* Independent position control mode"};
  if (name == "CV") return {"! Velocity control mode is not simulated"};
  if (name == "L") return {limits_enabled_ ? "* Limits enabled" : "* Limits disabled"};
  if (name == "LE") { limits_enabled_ = true; return {"*"}; }
  if (name == "LD") { limits_enabled_ = false; return {"*"}; }
  if (name == "I") { slaved_ = false; return {"*"}; }
  if (name == "S") { slaved_ = true; return {"*"}; }
  if (name == "A") {
    for (AxisState* axis : {&pan_, &tilt_}) {
      if (axis->pending) axis->target = axis->pending_target;
      axis->pending = false;
    }
    return {"*", Completion::kAfterMotion};
  }
  if (name == "H" || name == "HP" || name == "HT") {
    for (AxisState* axis : {&pan_, &tilt_}) {
      if ((name == "HP" && axis == &tilt_) || (name == "HT" && axis == &pan_)) continue;
      // Decelerate to a stop: the target becomes the stopping point.
      const double a = std::max(1.0, static_cast<double>(axis->registers.acceleration));
      axis->target = std::round(axis->position + axis->velocity * std::abs(axis->velocity) / (2 * a));
      axis->pending = false;
    }
    return {"*"};
  }
  if (name == "R") return {"*", Completion::kAfterReset};
  if (name == "V") return {"* " + options_.firmware};
  if (name == "O") return {"* Input 30 VDC @ 86 degF"};
  if (name == "DS" || name == "DR" || name == "DF") return {"*"};
  return {"! Illegal argument"};
}

Ptu46UnitModel::Response Ptu46UnitModel::AxisCommand(Axis axis, std::string_view rest, bool has_value,
                                                      long value, Seconds now) {
  AxisState& state = State(axis);
  AxisRegisters& r = state.registers;
  const std::string who = Capitalized(axis);
  const char what = rest[0];
  auto query = [&](const std::string& verbose_text, long number) {
    return Response{Value(verbose_text, std::to_string(number))};
  };
  switch (what) {
    case 'P':
    case 'O': {
      if (!has_value && what == 'P') {
        return query("Current " + who + " position is " + std::to_string(Position(axis, now)), Position(axis, now));
      }
      if (!has_value) return {"! Illegal argument"};
      if (!calibrated_) return {"! Axis Error"};
      const double base = state.pending ? state.pending_target : state.target;
      const long target = what == 'P' ? value : std::lround(base) + value;
      if (std::string error = Limits(axis, target); !error.empty()) return {error};
      if (slaved_) {
        state.pending = true;
        state.pending_target = static_cast<double>(target);
      } else {
        state.target = static_cast<double>(target);  // new targets take effect at once, even mid-move
      }
      return {"*"};
    }
    case 'R':
      if (has_value) return {"! Illegal argument"};
      return {Value(FormatArcsec(r.resolution_arcsec) + " seconds arc per " + who + " position",
                    FormatArcsec(r.resolution_arcsec))};
    case 'N':
    case 'X': {
      if (has_value) return {"! Illegal argument"};
      const long limit = !calibrated_ ? 0 : what == 'N' ? r.min_position : r.max_position;
      return query(std::string(what == 'N' ? "Minimum " : "Maximum ") + who + " position is " + std::to_string(limit),
                   limit);
    }
    case 'S':
      if (!has_value) return query("Target " + who + " speed is " + std::to_string(r.speed) + " positions/sec", r.speed);
      if (value > r.max_speed) {
        return {"! " + who + " speed cannot exceed " + std::to_string(r.max_speed) + " positions/sec"};
      }
      if (value < r.min_speed) return {"! Motor speed cannot be less than " + std::to_string(r.min_speed) + " pos/sec"};
      r.speed = value;
      return {"*"};
    case 'A':
      if (!has_value) {
        return query(who + " acceleration is " + std::to_string(r.acceleration) + " positions/sec^2", r.acceleration);
      }
      if (value <= 0) return {"! Illegal argument"};
      r.acceleration = value;
      return {"*"};
    case 'B':
      if (!has_value) return query(who + " base speed is " + std::to_string(r.base_speed) + " positions/sec", r.base_speed);
      r.base_speed = value;
      return {"*"};
    case 'U':
      if (!has_value) {
        return query("Maximum " + who + " speed is " + std::to_string(r.max_speed) + " positions/sec", r.max_speed);
      }
      r.max_speed = value;
      return {"*"};
    case 'L':
      if (!has_value) {
        return query("Minimum " + who + " speed is " + std::to_string(r.min_speed) + " positions/sec", r.min_speed);
      }
      r.min_speed = value;
      return {"*"};
    default:
      return {"! Illegal argument"};
  }
}

}  // namespace robotd::drivers::ptu46
