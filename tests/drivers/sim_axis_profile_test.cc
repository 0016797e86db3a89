#include "drivers/sim/axis_profile.h"

#include <cmath>

#include <gtest/gtest.h>

namespace robotd::drivers::sim {
namespace sim_axis_profile_test {

TEST(SimAxisProfile, TrapezoidTakesTheTimeTheKinematicsPredict) {
  // 2 rad at 1 rad/s with 2 rad/s^2: 0.5 s up, 1.5 s cruise, 0.5 s down.
  const AxisProfile move = AxisProfile::Plan(10.0, 0.0, 0.0, 2.0, 1.0, 2.0);
  EXPECT_NEAR(move.EndTime(), 12.5, 1e-9);
  EXPECT_NEAR(move.Position(10.5), 0.25, 1e-9);
  EXPECT_NEAR(move.Velocity(11.0), 1.0, 1e-9);
  EXPECT_NEAR(move.Position(12.5), 2.0, 1e-12);
  EXPECT_NEAR(move.Position(100), 2.0, 1e-12);
  EXPECT_EQ(move.Velocity(100), 0.0);
  EXPECT_NEAR(move.Position(9.0), 0.0, 1e-12);  // before the start it has not moved
}

TEST(SimAxisProfile, ShortMoveIsATriangle) {
  // 0.25 rad with 2 rad/s^2 peaks at sqrt(0.25 * 2) = 0.71 rad/s, below the 1 rad/s limit.
  const AxisProfile move = AxisProfile::Plan(0, 0, 0, -0.25, 1.0, 2.0);
  EXPECT_NEAR(move.EndTime(), 2 * std::sqrt(0.25 / 2.0), 1e-9);
  double peak = 0;
  for (double t = 0; t < move.EndTime(); t += 0.001) peak = std::max(peak, std::abs(move.Velocity(t)));
  EXPECT_LT(peak, 1.0);
}

TEST(SimAxisProfile, ReplanMidMoveIsContinuousAndBrakesBeforeReversing) {
  const AxisProfile first = AxisProfile::Plan(0, 0, 0, 3.0, 1.0, 2.0);
  const double t = 1.0, p = first.Position(t), v = first.Velocity(t);
  const AxisProfile back = AxisProfile::Plan(t, p, v, 0.0, 1.0, 2.0);
  EXPECT_NEAR(back.Position(t), p, 1e-12);
  EXPECT_NEAR(back.Velocity(t), v, 1e-12);
  EXPECT_GT(back.Position(t + 0.2), p);  // still moving on while braking
  for (double s = t; s < back.EndTime(); s += 0.01) {
    EXPECT_LE(std::abs(back.Velocity(s)), 1.0 + 1e-9);
    EXPECT_NEAR(back.Position(s + 0.001), back.Position(s), 0.0011 + 1e-9);  // continuous
  }
  EXPECT_NEAR(back.Position(back.EndTime()), 0.0, 1e-12);
}

TEST(SimAxisProfile, HaltBrakesToRest) {
  const AxisProfile move = AxisProfile::Plan(0, 0, 0, 5.0, 1.0, 2.0);
  const AxisProfile halted = move.Halted(2.0, 2.0);
  EXPECT_NEAR(halted.EndTime(), 2.5, 1e-9);
  EXPECT_NEAR(halted.Position(10), move.Position(2.0) + 0.25, 1e-9);
}

}  // namespace sim_axis_profile_test
}  // namespace robotd::drivers::sim
