#include "drivers/p2os/p2os_sip.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <numbers>

#include "core/text_case.h"

namespace robotd::drivers::p2os {
namespace {

std::string Lower(std::string_view text) { return ToLowerAscii(text); }

double WrapAngle(double radians) { return std::remainder(radians, 2 * std::numbers::pi); }

// Little-endian field reader that knows how much is left.
class FieldReader {
 public:
  explicit FieldReader(std::span<const uint8_t> data) : data_(data) {}
  size_t Left() const { return data_.size() - offset_; }
  uint8_t U8() { return data_[offset_++]; }
  uint16_t U16() {
    const uint16_t value = static_cast<uint16_t>(data_[offset_] | (data_[offset_ + 1] << 8));
    offset_ += 2;
    return value;
  }
  int16_t I16() { return static_cast<int16_t>(U16()); }

 private:
  std::span<const uint8_t> data_;
  size_t offset_ = 0;
};

}  // namespace

std::optional<RobotParams> ParamsForSubclass(std::string_view subclass) {
  const std::string name = Lower(subclass);
  RobotParams params;
  params.subclass = name;
  if (name == "p2at") return params;
  if (name == "p2at8") {
    params.range_conv_mm = 1.0;
    return params;
  }
  if (name == "p2at8+") {
    params.range_conv_mm = 1.0;
    params.dist_conv_mm = 0.465;
    return params;
  }
  return std::nullopt;
}

const std::vector<std::string>& KnownSubclasses() {
  static const std::vector<std::string> names = {"p2at", "p2at8", "p2at8+"};
  return names;
}

bool IsStandardSip(std::span<const uint8_t> data) { return !data.empty() && (data[0] & 0xF0) == 0x30; }

std::optional<StandardSip> ParseStandardSip(std::span<const uint8_t> data, const RobotParams& params) {
  // type, x, y, th, L, R, battery, stall/bumpers, control, flags, compass, sonar count
  constexpr size_t kMandatory = 1 + 2 + 2 + 2 + 2 + 2 + 1 + 2 + 2 + 2 + 1 + 1;
  if (!IsStandardSip(data) || data.size() < kMandatory) return std::nullopt;
  FieldReader in(data);
  StandardSip sip;
  sip.type = in.U8();
  sip.x_ticks = in.U16() & 0x7FFF;
  sip.y_ticks = in.U16() & 0x7FFF;
  sip.heading_units = in.I16();
  sip.left_mm_s = in.I16() * params.vel_conv;
  sip.right_mm_s = in.I16() * params.vel_conv;
  sip.battery_v = in.U8() / 10.0;
  const uint8_t stall_low = in.U8();
  const uint8_t stall_high = in.U8();
  sip.left_stall = (stall_low & 1) != 0;
  sip.rear_bumpers = stall_low >> 1;
  sip.right_stall = (stall_high & 1) != 0;
  sip.front_bumpers = stall_high >> 1;
  sip.control_rad = in.I16() * params.angle_conv_rad;
  sip.flags = in.U16();
  sip.motors_enabled = (sip.flags & 1) != 0;
  sip.compass_deg = in.U8() * 2;
  const int sonar_count = in.U8();
  if (in.Left() < static_cast<size_t>(sonar_count) * 3) return std::nullopt;
  for (int i = 0; i < sonar_count; ++i) {
    SonarReading reading;
    reading.number = in.U8();
    reading.range_mm = in.U16() * params.range_conv_mm;
    sip.sonars.push_back(reading);
  }
  // Optional fields, each read only when the packet still holds it.
  if (in.Left() >= 2) sip.grip_state = in.U16();
  if (in.Left() >= 1) sip.analog = in.U8();
  if (in.Left() >= 1) sip.digital_in = in.U8();
  if (in.Left() >= 1) sip.digital_out = in.U8();
  if (in.Left() >= 2) sip.battery_precise_v = in.U16() / 10.0;
  if (in.Left() >= 1) sip.charge_state = in.U8();
  if (in.Left() >= 2) sip.rot_vel_deg_s = in.I16() / 10.0;
  // Later ARCOS fields (fault flags, lateral velocity, temperature, state of charge, uC time,
  // flags3) are not used; their sizes are not confirmed by two sources.
  return sip;
}

double LinearMmPerS(const StandardSip& sip) { return (sip.left_mm_s + sip.right_mm_s) / 2; }

double AngularRadPerS(const StandardSip& sip, const RobotParams& params) {
  if (sip.rot_vel_deg_s) return *sip.rot_vel_deg_s * std::numbers::pi / 180;
  return (sip.right_mm_s - sip.left_mm_s) / 2 * params.diff_conv;
}

void SipOdometry::Update(const StandardSip& sip, const RobotParams& params) {
  const double heading = WrapAngle(sip.heading_units * params.angle_conv_rad);
  if (!started_ || rebase_) {
    started_ = true;
    rebase_ = false;
    last_x_ = sip.x_ticks;
    last_y_ = sip.y_ticks;
    last_heading_rad_ = heading;
    return;
  }
  auto unwrap = [](int delta) {
    if (delta > 0x4000) return delta - 0x8000;
    if (delta < -0x4000) return delta + 0x8000;
    return delta;
  };
  const double dx = unwrap(sip.x_ticks - last_x_) * params.dist_conv_mm / 1000;
  const double dy = unwrap(sip.y_ticks - last_y_) * params.dist_conv_mm / 1000;
  const double dtheta = WrapAngle(heading - last_heading_rad_);
  // The robot integrates in its own frame; ours differs from it by a fixed rotation.
  const double offset = pose_.theta_rad - last_heading_rad_;
  pose_.x_m += std::cos(offset) * dx - std::sin(offset) * dy;
  pose_.y_m += std::sin(offset) * dx + std::cos(offset) * dy;
  pose_.theta_rad = WrapAngle(pose_.theta_rad + dtheta);
  last_x_ = sip.x_ticks;
  last_y_ = sip.y_ticks;
  last_heading_rad_ = heading;
}

}  // namespace robotd::drivers::p2os
