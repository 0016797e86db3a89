#include "drivers/p2os/p2os_robot_model.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "core/options_check.h"
#include "core/units.h"
namespace robotd::drivers::p2os {
namespace {

constexpr double kStepSeconds = 0.001;

void PutU16(Bytes& out, int value) {
  const auto bits = static_cast<uint16_t>(value);
  out.push_back(static_cast<uint8_t>(bits & 0xFF));
  out.push_back(static_cast<uint8_t>(bits >> 8));
}

int Wrap15(double ticks) {
  const long value = std::lround(ticks);
  return static_cast<int>(((value % 0x8000) + 0x8000) % 0x8000);
}

double Approach(double value, double target, double step) { return value + std::clamp(target - value, -step, step); }

}  // namespace

void P2osRobotOptions::Check() const {
  OptionsCheck("P2osRobotOptions")
      .That(ParamsForSubclass(subclass).has_value(), "subclass", "unknown subclass \"" + subclass + "\"")
      .Positive("sip_period", sip_period.count())
      .Positive("watchdog", watchdog.count())
      .Positive("acceleration_mm_s2", acceleration_mm_s2)
      .Positive("rot_acceleration_deg_s2", rot_acceleration_deg_s2)
      .AtLeast("battery_v", battery_v, 0)
      .InRange("sonar_count", sonar_count, 0, 16)
      .AtLeast("sonar_range_mm", sonar_range_mm, 0);
}

P2osRobotModel::P2osRobotModel(P2osRobotOptions options) : options_(std::move(options)) {
  options_.Check();
  params_ = *ParamsForSubclass(options_.subclass);
  params_.subclass = options_.subclass;
}

std::vector<Bytes> P2osRobotModel::Receive(std::span<const uint8_t> data, Seconds now) {
  Advance(now);
  const auto command = DecodeCommand(data);
  if (!command) return {};
  const uint8_t number = command->command;
  switch (link_) {
    case Link::kWaitSync0:
    case Link::kWaitSync1:
    case Link::kWaitSync2: {
      // Only the sync packets count here; each is echoed, SYNC2 with the robot's names.
      if (number == 0) {
        link_ = Link::kWaitSync1;
        return {Bytes{0}};
      }
      if (number == 1 && link_ == Link::kWaitSync1) {
        link_ = Link::kWaitSync2;
        return {Bytes{1}};
      }
      if (number == 2 && link_ == Link::kWaitSync2) {
        link_ = Link::kConnected;
        Bytes reply = {2};
        for (const std::string* text : {&options_.name, &options_.robot_class, &options_.subclass}) {
          reply.insert(reply.end(), text->begin(), text->end());
          reply.push_back(0);
        }
        return {reply};
      }
      if (number <= 2) link_ = Link::kWaitSync0;  // out of order: start over
      return {};
    }
    case Link::kConnected:
      if (number == kOpen) {
        link_ = Link::kOpen;
        motors_enabled_ = false;  // motors are disabled after every connect (manual)
        setpoint_v_ = setpoint_w_ = 0;
        last_packet_ = now;
        next_sip_ = now;
      } else if (number == kClose) {
        link_ = Link::kWaitSync0;
      }
      return {};
    case Link::kOpen:
      last_packet_ = now;
      if (watchdog_tripped_) {
        // "On the next client command the robot resumes and accelerates back to its last
        // speed/heading setpoints" -- unless that command sets new ones.
        watchdog_tripped_ = false;
        const double old_v = setpoint_v_, old_w = setpoint_w_;
        Command(*command);
        // Resumed: part of the setpoint from before the stop is in force again, kept (PULSE) or
        // sent again (a keep-alive repeating the old VEL).
        const bool resumed =
            (setpoint_v_ != 0 && setpoint_v_ == old_v) || (setpoint_w_ != 0 && setpoint_w_ == old_w);
        wakes_.push_back(WatchdogWake{now, number, setpoint_v_, setpoint_w_, resumed});
        return {};
      }
      Command(*command);
      return {};
  }
  return {};
}

void P2osRobotModel::Command(const DecodedCommand& command) {
  const int value = command.integer.value_or(0);
  switch (command.command) {
    case kClose:
      link_ = Link::kWaitSync0;
      motors_enabled_ = false;
      setpoint_v_ = setpoint_w_ = 0;
      v_mm_s_ = w_rad_s_ = 0;
      break;
    case kEnable:
      motors_enabled_ = value != 0;
      break;
    case kSetOdometry:
      x_mm_ = y_mm_ = theta_rad_ = 0;
      break;
    case kVel:
      setpoint_v_ = std::clamp<double>(value, -params_.max_velocity_mm_s, params_.max_velocity_mm_s);
      break;
    case kRVel:
      setpoint_w_ =
          std::clamp<double>(value, -params_.max_rot_velocity_deg_s, params_.max_rot_velocity_deg_s) *
          kDegree;
      break;
    case kVel2: {
      const auto [left, right] = SplitVel2Argument(value);
      const double l = left * params_.vel2_divisor_mm_s, r = right * params_.vel2_divisor_mm_s;
      setpoint_v_ = (l + r) / 2;
      setpoint_w_ = (r - l) / 2 * params_.diff_conv;
      break;
    }
    case kStop:
      setpoint_v_ = setpoint_w_ = 0;
      break;
    case kEStop:
      setpoint_v_ = setpoint_w_ = 0;
      v_mm_s_ = w_rad_s_ = 0;  // ignores the deceleration
      break;
    default:
      break;  // PULSE, OPEN and the rest: keep-alive only
  }
}

void P2osRobotModel::Advance(Seconds now) {
  while (last_update_ + Seconds(kStepSeconds) <= now) {
    last_update_ += Seconds(kStepSeconds);
    if (link_ == Link::kOpen && !watchdog_tripped_ && last_update_ - last_packet_ > options_.watchdog) {
      watchdog_tripped_ = true;
    }
    const bool driving =
        link_ == Link::kOpen && motors_enabled_ && !watchdog_tripped_ && !left_stall_ && !right_stall_;
    const double v_target = driving ? setpoint_v_ : 0;
    const double w_target = driving ? setpoint_w_ : 0;
    v_mm_s_ = Approach(v_mm_s_, v_target, options_.acceleration_mm_s2 * kStepSeconds);
    w_rad_s_ = Approach(w_rad_s_, w_target, options_.rot_acceleration_deg_s2 * kDegree * kStepSeconds);
    x_mm_ += v_mm_s_ * std::cos(theta_rad_) * kStepSeconds;
    y_mm_ += v_mm_s_ * std::sin(theta_rad_) * kStepSeconds;
    theta_rad_ = std::remainder(theta_rad_ + w_rad_s_ * kStepSeconds, 2 * std::numbers::pi);
  }
}

std::optional<Bytes> P2osRobotModel::DueSip(Seconds now) {
  Advance(now);
  if (link_ != Link::kOpen || now < next_sip_) return std::nullopt;
  next_sip_ = std::max(next_sip_ + options_.sip_period, now);
  return BuildSip();
}

Bytes P2osRobotModel::BuildSip() const {
  const bool moving = std::abs(v_mm_s_) > 0.5 || std::abs(w_rad_s_) > 0.001;
  Bytes sip = {static_cast<uint8_t>(moving ? 0x33 : 0x32)};
  PutU16(sip, Wrap15(x_mm_ / params_.dist_conv_mm));
  PutU16(sip, Wrap15(y_mm_ / params_.dist_conv_mm));
  const long heading = std::lround(theta_rad_ / params_.angle_conv_rad);
  PutU16(sip, static_cast<int>(((heading % 4096) + 4096) % 4096));
  // Wheel speeds that give (R - L) / 2 * DiffConvFactor = turn rate.
  const double half_difference = w_rad_s_ / params_.diff_conv;
  PutU16(sip, static_cast<int>(std::lround((v_mm_s_ - half_difference) / params_.vel_conv)));
  PutU16(sip, static_cast<int>(std::lround((v_mm_s_ + half_difference) / params_.vel_conv)));
  sip.push_back(static_cast<uint8_t>(std::clamp<long>(std::lround(options_.battery_v * 10), 0, 255)));
  sip.push_back(static_cast<uint8_t>((left_stall_ ? 1 : 0) | (rear_bumpers_ << 1)));
  sip.push_back(static_cast<uint8_t>((right_stall_ ? 1 : 0) | (front_bumpers_ << 1)));
  PutU16(sip, static_cast<int>(heading % 4096));  // control: heading setpoint (we hold the heading)
  PutU16(sip, motors_enabled_ ? 1 : 0);           // flags
  sip.push_back(0);                               // compass
  const int sonars = std::clamp(options_.sonar_count, 0, 16);
  sip.push_back(static_cast<uint8_t>(sonars));
  for (int i = 0; i < sonars; ++i) {
    sip.push_back(static_cast<uint8_t>(i));
    PutU16(sip, static_cast<int>(std::lround(options_.sonar_range_mm / params_.range_conv_mm)));
  }
  PutU16(sip, 0);    // grip state / timer
  sip.push_back(0);  // analog
  sip.push_back(0);  // digital in
  sip.push_back(0);  // digital out
  if (options_.arcos_fields) {
    PutU16(sip, static_cast<int>(std::lround(options_.battery_v * 10)));
    sip.push_back(0);  // charge state
    PutU16(sip, static_cast<int>(std::lround(w_rad_s_ / kDegree * 10)));
  }
  return sip;
}

}  // namespace robotd::drivers::p2os
