#include "drivers/p2os/p2os_robot_model.h"

#include <gtest/gtest.h>

namespace robotd::drivers::p2os {
namespace p2os_robot_model_test {

// The data bytes of a command packet.
Bytes Data(uint8_t command) { return Bytes{command}; }
Bytes Data(uint8_t command, int value) {
  const Bytes packet = CommandPacket(command, value);
  return Bytes(packet.begin() + 3, packet.end() - 2);
}

// Keeps the link alive (PULSE every 100 ms) from `from` to `to`.
void Hold(P2osRobotModel& robot, double from, double to) {
  for (double t = from; t <= to + 1e-9; t += 0.1) robot.Receive(Data(kPulse), Seconds(t));
}

P2osRobotModel OpenRobot(Seconds& now) {
  P2osRobotOptions options;
  options.watchdog = Seconds(0.5);
  P2osRobotModel robot(options);
  EXPECT_EQ(robot.Receive(Data(0), now), std::vector<Bytes>{Bytes{0}});
  EXPECT_EQ(robot.Receive(Data(1), now), std::vector<Bytes>{Bytes{1}});
  const auto sync2 = robot.Receive(Data(2), now);
  EXPECT_EQ(sync2.size(), 1u);
  robot.Receive(Data(kOpen), now);
  EXPECT_EQ(robot.link(), P2osRobotModel::Link::kOpen);
  return robot;
}

TEST(P2osRobotModel, Sync2NamesTheRobotAndOutOfOrderSyncStartsOver) {
  P2osRobotModel robot(P2osRobotOptions{});
  EXPECT_TRUE(robot.Receive(Data(2), Seconds(0)).empty());
  EXPECT_TRUE(robot.Receive(Data(kVel, 100), Seconds(0)).empty());  // ignored before the sync
  robot.Receive(Data(0), Seconds(0));
  robot.Receive(Data(1), Seconds(0));
  const auto reply = robot.Receive(Data(2), Seconds(0));
  ASSERT_EQ(reply.size(), 1u);
  const std::string text(reply[0].begin() + 1, reply[0].end());
  EXPECT_EQ(text, std::string("robotd-sim\0Pioneer\0p2at8+\0", 26));
  EXPECT_EQ(robot.link(), P2osRobotModel::Link::kConnected);
}

TEST(P2osRobotModel, MotorsStayOffUntilEnabled) {
  Seconds now{0};
  P2osRobotModel robot = OpenRobot(now);
  EXPECT_FALSE(robot.motors_enabled());
  robot.Receive(Data(kVel, 300), now);
  robot.Advance(Seconds(0.3));
  EXPECT_EQ(robot.velocity_mm_s(), 0);
  robot.Receive(Data(kEnable, 1), Seconds(0.3));
  Hold(robot, 0.3, 2.3);
  EXPECT_NEAR(robot.velocity_mm_s(), 300, 1e-6);
  EXPECT_GT(robot.pose_mm().x_m, 300);
}

TEST(P2osRobotModel, WatchdogStopsAndTheNextPacketRevivesTheSetpoint) {
  Seconds now{0};
  P2osRobotModel robot = OpenRobot(now);
  robot.Receive(Data(kEnable, 1), now);
  robot.Receive(Data(kVel, 200), now);
  robot.Advance(Seconds(1.0));  // no packet for 1 s > 0.5 s watchdog
  EXPECT_TRUE(robot.watchdog_tripped());
  EXPECT_EQ(robot.velocity_mm_s(), 0);
  robot.Receive(Data(kPulse), Seconds(1.0));  // the danger the driver avoids
  Hold(robot, 1.0, 2.0);
  EXPECT_NEAR(robot.velocity_mm_s(), 200, 1e-6);
  // A zero-motion packet instead keeps it stopped.
  robot.Advance(Seconds(3.5));  // tripped at 2.5 s, then decelerated
  EXPECT_TRUE(robot.watchdog_tripped());
  EXPECT_EQ(robot.velocity_mm_s(), 0);
  robot.Receive(Data(kStop), Seconds(3.5));
  Hold(robot, 3.6, 4.5);
  EXPECT_EQ(robot.velocity_mm_s(), 0);
}

TEST(P2osRobotModel, SipsComeEveryPeriodOnlyWhileOpen) {
  P2osRobotModel closed(P2osRobotOptions{});
  EXPECT_FALSE(closed.DueSip(Seconds(1)).has_value());
  Seconds now{0};
  P2osRobotModel robot = OpenRobot(now);
  int sips = 0;
  for (int ms = 0; ms < 1000; ms += 10) sips += robot.DueSip(Seconds(ms / 1000.0)).has_value();
  EXPECT_EQ(sips, 10);
  const auto sip = ParseStandardSip(*robot.DueSip(Seconds(1.0)), robot.params());
  ASSERT_TRUE(sip.has_value());
  EXPECT_NEAR(sip->battery_v, 12.6, 1e-9);
}

TEST(P2osRobotModel, Vel2AndEStop) {
  Seconds now{0};
  P2osRobotModel robot = OpenRobot(now);
  robot.Receive(Data(kEnable, 1), now);
  robot.Receive(Data(kVel2, Vel2Argument(10, 20)), now);  // 200 and 400 mm/s
  EXPECT_NEAR(robot.setpoint_mm_s(), 300, 1e-9);
  Hold(robot, 0, 2);
  EXPECT_NEAR(robot.turn_rate_rad_s(), 100 * 0.0034, 1e-6);
  robot.Receive(Data(kEStop), Seconds(2));
  EXPECT_EQ(robot.velocity_mm_s(), 0);
  EXPECT_EQ(robot.turn_rate_rad_s(), 0);
}

}  // namespace p2os_robot_model_test
}  // namespace robotd::drivers::p2os
