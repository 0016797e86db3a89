#include "drivers/p2os/p2os_sip.h"

#include "drivers/p2os/p2os_packet.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace robotd::drivers::p2os {
namespace p2os_sip_test {

void Put16(Bytes& out, int value) {
  out.push_back(static_cast<uint8_t>(value & 0xff));
  out.push_back(static_cast<uint8_t>((value >> 8) & 0xff));
}

// A SIP laid out field by field as the P2OS manual appendix lists them.
Bytes Sip(int x, int y, int th, int left, int right, bool with_tail, bool with_arcos) {
  Bytes sip = {0x33};
  Put16(sip, x);
  Put16(sip, y);
  Put16(sip, th);
  Put16(sip, left);
  Put16(sip, right);
  sip.push_back(124);                  // 12.4 V
  sip.push_back(0x01 | (0x05 << 1));   // left stall, rear bumpers 0 and 2
  sip.push_back(0x00 | (0x40 << 1));   // front bumper 6
  Put16(sip, 100);                     // control
  Put16(sip, 0x0001);                  // motors enabled
  sip.push_back(45);                   // compass: 90 deg
  sip.push_back(2);                    // two sonar readings
  sip.push_back(3);
  Put16(sip, 1000);
  sip.push_back(11);
  Put16(sip, 500);
  if (with_tail) {
    Put16(sip, 0);
    sip.push_back(128);
    sip.push_back(0x0f);
    sip.push_back(0xf0);
  }
  if (with_arcos) {
    Put16(sip, 127);   // 12.7 V
    sip.push_back(1);
    Put16(sip, -150);  // -15 deg/s
  }
  return sip;
}

TEST(P2osSip, SubclassPicksTheFactors) {
  EXPECT_DOUBLE_EQ(ParamsForSubclass("p2at")->dist_conv_mm, 1.32);
  EXPECT_DOUBLE_EQ(ParamsForSubclass("p2at")->range_conv_mm, 0.268);
  EXPECT_DOUBLE_EQ(ParamsForSubclass("P2AT8")->range_conv_mm, 1.0);
  EXPECT_DOUBLE_EQ(ParamsForSubclass("p2at8+")->dist_conv_mm, 0.465);
  EXPECT_DOUBLE_EQ(ParamsForSubclass("p2at8+")->angle_conv_rad, 0.001534);
  EXPECT_FALSE(ParamsForSubclass("p3dx").has_value());
}

TEST(P2osSip, ParsesMandatoryFields) {
  const RobotParams params = *ParamsForSubclass("p2at");
  const Bytes data = Sip(0x8000 | 1234, 42, 1024, 100, 300, false, false);
  const auto sip = ParseStandardSip(data, params);
  ASSERT_TRUE(sip.has_value());
  EXPECT_EQ(sip->x_ticks, 1234);  // the 16th bit is not position
  EXPECT_EQ(sip->y_ticks, 42);
  EXPECT_EQ(sip->heading_units, 1024);
  EXPECT_DOUBLE_EQ(sip->left_mm_s, 100);
  EXPECT_DOUBLE_EQ(sip->right_mm_s, 300);
  EXPECT_DOUBLE_EQ(sip->battery_v, 12.4);
  EXPECT_TRUE(sip->left_stall);
  EXPECT_FALSE(sip->right_stall);
  EXPECT_EQ(sip->rear_bumpers, 0x05);
  EXPECT_EQ(sip->front_bumpers, 0x40);
  EXPECT_TRUE(sip->motors_enabled);
  EXPECT_EQ(sip->compass_deg, 90);
  ASSERT_EQ(sip->sonars.size(), 2u);
  EXPECT_EQ(sip->sonars[1].number, 11);
  EXPECT_DOUBLE_EQ(sip->sonars[0].range_mm, 1000 * 0.268);
  EXPECT_FALSE(sip->grip_state.has_value());
  EXPECT_FALSE(sip->rot_vel_deg_s.has_value());
  EXPECT_DOUBLE_EQ(LinearMmPerS(*sip), 200);
  EXPECT_DOUBLE_EQ(AngularRadPerS(*sip, params), 100 * 0.0034);
}

TEST(P2osSip, OptionalTrailingFieldsOnlyWhenPresent) {
  const RobotParams params = *ParamsForSubclass("p2at8+");
  const auto tail = ParseStandardSip(Sip(0, 0, 0, 0, 0, true, false), params);
  ASSERT_TRUE(tail.has_value());
  EXPECT_EQ(tail->analog, 128);
  EXPECT_EQ(tail->digital_out, 0xf0);
  EXPECT_FALSE(tail->battery_precise_v.has_value());
  const auto arcos = ParseStandardSip(Sip(0, 0, 0, 100, 300, true, true), params);
  ASSERT_TRUE(arcos.has_value());
  EXPECT_DOUBLE_EQ(*arcos->battery_precise_v, 12.7);
  EXPECT_EQ(arcos->charge_state, 1);
  EXPECT_DOUBLE_EQ(*arcos->rot_vel_deg_s, -15);
  // The rotvel field wins over the wheel difference.
  EXPECT_NEAR(AngularRadPerS(*arcos, params), -15 * std::numbers::pi / 180, 1e-12);
}

TEST(P2osSip, TooShortOrWrongTypeIsRejected) {
  const RobotParams params = *ParamsForSubclass("p2at");
  Bytes data = Sip(0, 0, 0, 0, 0, false, false);
  data.pop_back();  // the last sonar reading cut off
  data.pop_back();
  EXPECT_FALSE(ParseStandardSip(data, params).has_value());
  EXPECT_FALSE(ParseStandardSip(Bytes{0x32, 0, 0}, params).has_value());
  Bytes config = Sip(0, 0, 0, 0, 0, false, false);
  config[0] = 0x20;
  EXPECT_FALSE(IsStandardSip(config));
  EXPECT_FALSE(ParseStandardSip(config, params).has_value());
  config[0] = 0x3F;
  EXPECT_TRUE(IsStandardSip(config));
}

TEST(P2osSip, OdometryUnwraps15BitCountersAndStartsAtZero) {
  const RobotParams params = *ParamsForSubclass("p2at");
  SipOdometry odometry;
  auto feed = [&](int x, int y, int th) {
    odometry.Update(*ParseStandardSip(Sip(x, y, th, 0, 0, false, false), params), params);
  };
  feed(0x7F00, 100, 0);  // the robot's counters start anywhere
  EXPECT_TRUE(odometry.HasPose());
  EXPECT_DOUBLE_EQ(odometry.PoseSinceStart().x_m, 0);
  feed(0x0040, 100, 0);  // +0x140 ticks across the wrap
  EXPECT_NEAR(odometry.PoseSinceStart().x_m, 0x140 * 1.32 / 1000, 1e-9);
  feed(0x7FF0, 100, 0);  // and back across it: -0x50
  EXPECT_NEAR(odometry.PoseSinceStart().x_m, (0x140 - 0x50) * 1.32 / 1000, 1e-9);
  EXPECT_NEAR(odometry.PoseSinceStart().y_m, 0, 1e-12);
}

TEST(P2osSip, OdometryIsInTheStartFrameAndSurvivesARebase) {
  const RobotParams params = *ParamsForSubclass("p2at");
  SipOdometry odometry;
  auto feed = [&](int x, int y, int th) {
    odometry.Update(*ParseStandardSip(Sip(x, y, th, 0, 0, false, false), params), params);
  };
  feed(1000, 1000, 1024);  // facing +y in the robot's frame (1024 units = 90 deg)
  feed(1000, 1100, 1024);  // 100 ticks forward
  EXPECT_NEAR(odometry.PoseSinceStart().x_m, 0.132, 1e-9);  // forward is +x in the start frame
  EXPECT_NEAR(odometry.PoseSinceStart().y_m, 0, 1e-5);     // 1024 units is 90 deg to 2e-5 rad
  feed(1000, 1100, 2048);  // turned left 90 deg
  EXPECT_NEAR(odometry.PoseSinceStart().theta_rad, 1024 * 0.001534, 1e-9);
  odometry.Rebase();  // reconnected; the robot's counters were reset to 0
  feed(0, 0, 0);
  EXPECT_NEAR(odometry.PoseSinceStart().x_m, 0.132, 1e-9);
  feed(100, 0, 0);  // forward again: +y in the start frame
  EXPECT_NEAR(odometry.PoseSinceStart().x_m, 0.132, 1e-4);
  EXPECT_NEAR(odometry.PoseSinceStart().y_m, 0.132, 1e-4);
}

}  // namespace p2os_sip_test
}  // namespace robotd::drivers::p2os
