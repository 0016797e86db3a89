// BaseMotion against a unicycle integrated here (no driver): a turn then a drive ends where asked,
// backwards drives work, a wall (no progress) and the base's stall bit end the move as stalled,
// and a move that cannot finish times out.
#include <gtest/gtest.h>

#include <cmath>

#include "navigation/base_motion.h"
#include "navigation/place_signature.h"

namespace robotd::navigation {
namespace base_motion_test {

struct Unicycle {
  drivers::BaseState state;
  double wall_x_m = 1e9;  // the robot cannot pass x > wall_x_m
  void Advance(const VelocitySetpoint& v, double dt) {
    state.odometry.theta_rad += v.angular_radps * dt;
    const double x = state.odometry.x_m + v.linear_mps * std::cos(state.odometry.theta_rad) * dt;
    if (x <= wall_x_m) state.odometry.x_m = x;
    state.odometry.y_m += v.linear_mps * std::sin(state.odometry.theta_rad) * dt;
  }
};

MotionStatus Drive(BaseMotion& motion, Unicycle& robot, double max_s = 60) {
  const double dt = 0.05;
  for (double t = 0; t < max_s; t += dt) {
    const VelocitySetpoint v = motion.Step(robot.state, t);
    if (motion.status() != MotionStatus::kRunning) break;
    robot.Advance(v, dt);
  }
  return motion.status();
}

TEST(BaseMotionTest, TurnsThenDrivesToTheTarget) {
  Unicycle robot;
  BaseMotion motion(M_PI / 2, 1.0);
  ASSERT_EQ(Drive(motion, robot), MotionStatus::kDone);
  EXPECT_NEAR(robot.state.odometry.theta_rad, M_PI / 2, 0.02);
  EXPECT_NEAR(robot.state.odometry.x_m, 0.0, 0.03);
  EXPECT_NEAR(robot.state.odometry.y_m, 1.0, 0.02);
  EXPECT_NEAR(motion.driven_m(), 1.0, 0.02);
}

TEST(BaseMotionTest, TurnsTheShortWayAndDrivesBackwards) {
  Unicycle robot;
  BaseMotion motion(3 * M_PI / 2, -0.5);  // = -90 degrees
  ASSERT_EQ(Drive(motion, robot), MotionStatus::kDone);
  EXPECT_NEAR(WrapAngle(robot.state.odometry.theta_rad), -M_PI / 2, 0.02);
  EXPECT_NEAR(robot.state.odometry.y_m, 0.5, 0.02);  // backwards while facing -y
}

TEST(BaseMotionTest, AWallWithoutAStallBitIsDetectedByNoProgress) {
  Unicycle robot;
  robot.wall_x_m = 0.3;
  BaseMotion motion(0, 1.0);
  EXPECT_EQ(Drive(motion, robot), MotionStatus::kStalled);
  EXPECT_NEAR(motion.driven_m(), 0.3, 0.02);
}

TEST(BaseMotionTest, TheStallBitEndsTheMove) {
  Unicycle robot;
  BaseMotion motion(0, 1.0);
  motion.Step(robot.state, 0);
  robot.state.stalled = true;
  motion.Step(robot.state, 0.05);
  EXPECT_EQ(motion.status(), MotionStatus::kStalled);
  EXPECT_EQ(motion.Step(robot.state, 0.1).linear_mps, 0.0);
}

TEST(BaseMotionTest, AMoveThatNeverProgressesTimesOut) {
  Unicycle robot;
  BaseMotion motion(M_PI / 2, 0);
  const double dt = 0.05;
  for (double t = 0; t < 60 && motion.status() == MotionStatus::kRunning; t += dt) motion.Step(robot.state, t);
  EXPECT_EQ(motion.status(), MotionStatus::kTimedOut);  // the robot never turned
}

TEST(BaseMotionTest, BadOptionsAreRefusedByName) {
  BaseMotionOptions options;
  options.linear_speed_mps = 0;
  try {
    BaseMotion motion(0, 1, options);
    FAIL();
  } catch (const std::invalid_argument& error) {
    EXPECT_NE(std::string(error.what()).find("BaseMotionOptions.linear_speed_mps"), std::string::npos);
  }
  EXPECT_THROW(BaseMotion(NAN, 1), std::invalid_argument);
}

}  // namespace base_motion_test
}  // namespace robotd::navigation
