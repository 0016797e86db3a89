// The simulated base and PTU through their driver interfaces: unicycle kinematics, stalls against
// walls, odometry drift from noise and slip, PTU limits, finite speed and settling.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "drivers/sim/sim_base.h"
#include "drivers/sim/sim_pan_tilt.h"
#include "drivers/sim/simulation.h"
#include "support/angles.h"
#include "support/stepping_clock.h"
#include "tests/drivers/support/sim_test_support.h"

namespace robotd::drivers::sim {
namespace sim_simulation_test {
using ::robotd::test_support::kDeg;

struct Rig {
  explicit Rig(SimulationOptions options = Ideal(), World world = MakeEmptyRoom(10, 10, 2.6))
      : clock(std::make_shared<::robotd::test_support::SteppingClock>()),
        simulation(
            std::make_shared<Simulation>(std::make_shared<const World>(std::move(world)), clock, options)),
        base(simulation),
        ptu(simulation) {
    base.Open();
    ptu.Open();
  }
  static SimulationOptions Ideal() {
    SimulationOptions options;
    options.base.odometry_noise_m_per_sqrt_m = 0;
    options.base.odometry_noise_rad_per_sqrt_m = 0;
    options.base.odometry_noise_rad_per_sqrt_rad = 0;
    options.base.wheel_slip = 0;
    options.start_pose = {5, 5, 0};
    return options;
  }
  void Run(double seconds) { clock->Advance(seconds); }
  std::shared_ptr<::robotd::test_support::SteppingClock> clock;
  std::shared_ptr<Simulation> simulation;
  SimBase base;
  SimPanTilt ptu;
};

TEST(SimBase, DrivesStraightAndTurnsLikeAUnicycle) {
  Rig rig;
  rig.base.SetVelocity(0.5, 0);
  rig.Run(4.0);
  rig.base.Stop();
  rig.Run(2.0);
  // 0.5 m/s for 4 s with 0.5 m/s^2 ramps: 2 m minus the ramp-up shortfall (0.25 m) plus the ramp-down run-on (0.25 m).
  const Pose2D pose = rig.simulation->TrueBasePose();
  EXPECT_NEAR(pose.x_m, 7.0, 0.01);
  EXPECT_NEAR(pose.y_m, 5.0, 1e-9);
  const BaseState state = rig.base.State();
  EXPECT_NEAR(state.odometry.x_m, 2.0, 0.01);  // odometry starts at Open
  EXPECT_EQ(state.linear_mps, 0);
  EXPECT_TRUE(state.motors_enabled);
  EXPECT_FALSE(state.stalled);

  // A quarter turn in place.
  rig.base.SetVelocity(0, 0.5);
  rig.Run(std::numbers::pi / 2 / 0.5);
  rig.base.Stop();
  rig.Run(2.0);
  EXPECT_NEAR(rig.simulation->TrueBasePose().theta_rad, std::numbers::pi / 2, 0.01);
  EXPECT_NEAR(rig.simulation->TrueBasePose().x_m, 7.0, 0.01);
}

TEST(SimBase, ArcHasRadiusVOverOmega) {
  Rig rig;
  rig.base.SetVelocity(0.4, 0.2);  // radius 2 m
  rig.Run(1.0);                   // ramps done
  const Pose2D a = rig.simulation->TrueBasePose();
  rig.Run(std::numbers::pi / 0.2);  // half a circle at full rate
  const Pose2D b = rig.simulation->TrueBasePose();
  EXPECT_NEAR(std::hypot(b.x_m - a.x_m, b.y_m - a.y_m), 4.0, 0.02);
}

TEST(SimBase, WallStopsTheRobotAndReportsAStall) {
  Rig rig;  // room 10 x 10, robot at (5, 5) facing +x: the wall is 5 m ahead
  rig.base.SetVelocity(0.8, 0);
  rig.Run(12.0);
  const Pose2D pose = rig.simulation->TrueBasePose();
  EXPECT_NEAR(pose.x_m, 10 - rig.simulation->options().base.radius_m, 0.01);
  BaseState state = rig.base.State();
  EXPECT_TRUE(state.stalled);
  EXPECT_EQ(state.linear_mps, 0);
  EXPECT_NEAR(state.odometry.x_m, pose.x_m - 5, 0.01);  // stalled wheels do not count
  // Backing off frees it.
  rig.base.SetVelocity(-0.3, 0);
  rig.Run(1.0);
  state = rig.base.State();
  EXPECT_FALSE(state.stalled);
  EXPECT_LT(rig.simulation->TrueBasePose().x_m, pose.x_m - 0.1);
}

TEST(SimBase, OdometryDriftsWithNoiseAndSlipButRepeatsWithTheSeed) {
  SimulationOptions options = Rig::Ideal();
  options.base.wheel_slip = 0.05;
  Rig slipping(options);
  slipping.base.SetVelocity(0.5, 0);
  slipping.Run(6.0);
  // Odometry over-reads by the slip: the ground moved 5 % less than the wheels.
  const double travelled = slipping.simulation->TrueBasePose().x_m - 5;
  EXPECT_NEAR(slipping.base.State().odometry.x_m, travelled / 0.95, 0.005);

  options = Rig::Ideal();
  options.base.odometry_noise_m_per_sqrt_m = 0.02;
  options.base.odometry_noise_rad_per_sqrt_m = 0.01;
  auto drive = [&](uint64_t seed) {
    options.base.seed = seed;
    Rig rig(options, MakeEmptyRoom(30, 30, 2.6));
    rig.base.SetVelocity(0.5, 0.05);
    rig.Run(20.0);
    const Pose2D truth = rig.simulation->TrueBasePose();
    const Pose2D odometry = rig.base.State().odometry;
    return std::hypot(odometry.x_m - (truth.x_m - 5), odometry.y_m - (truth.y_m - 5));
  };
  const double error1 = drive(1), error1_again = drive(1), error2 = drive(2);
  EXPECT_GT(error1, 1e-3);
  EXPECT_DOUBLE_EQ(error1, error1_again);
  EXPECT_NE(error1, error2);
}

TEST(SimBase, RefusesCommandsWhenClosedAndClampsToLimits) {
  Rig rig;
  rig.base.SetVelocity(10, 0);
  rig.Run(3.0);  // ramps up for 2.4 s, 2.2 m: still clear of the wall
  EXPECT_NEAR(rig.base.State().linear_mps, rig.simulation->options().base.max_linear_mps, 1e-9);
  rig.base.Close();
  EXPECT_THROW(rig.base.SetVelocity(0.1, 0), DriverError);
  EXPECT_FALSE(rig.base.State().motors_enabled);
}

TEST(SimPanTilt, HasThePtu46LimitsAndResolution) {
  Rig rig;
  const PanTiltLimits limits = rig.ptu.Limits();
  const double step = 185.1428 / 3600 * kDeg;
  EXPECT_NEAR(limits.pan_resolution_rad, step, 1e-12);
  EXPECT_NEAR(limits.pan_max_rad, 3090 * step, 1e-9);  // +158.9 deg
  EXPECT_NEAR(limits.pan_min_rad, -3090 * step, 1e-9);
  EXPECT_NEAR(limits.tilt_min_rad, -907 * step, 1e-9);  // -46.6 deg
  EXPECT_NEAR(limits.tilt_max_rad, 604 * step, 1e-9);   // +31.1 deg
  EXPECT_THROW(rig.ptu.MoveTo({170 * kDeg, 0}), DriverError);
  EXPECT_THROW(rig.ptu.MoveTo({0, 40 * kDeg}), DriverError);
  EXPECT_NO_THROW(rig.ptu.MoveTo({-158 * kDeg, -46 * kDeg}));
}

TEST(SimPanTilt, SweepTakesSimulatedTimeAndSettles) {
  Rig rig;
  const PanTiltLimits limits = rig.ptu.Limits();
  const double speed = limits.max_pan_speed_rad_s;  // 1000 steps/s
  const double accel = 2000 * limits.pan_resolution_rad;
  rig.ptu.MoveTo({90 * kDeg, 0});
  const double move_s = 90 * kDeg / speed + speed / accel;  // cruise + the time lost to both ramps
  const double settled_s = move_s + rig.simulation->options().pan_tilt.settle_time_s;
  EXPECT_FALSE(rig.ptu.AwaitCompletion(Seconds(move_s * 0.5)));
  const double halfway = rig.ptu.Position().pan_rad;
  EXPECT_GT(halfway, 10 * kDeg);
  EXPECT_LT(halfway, 80 * kDeg);
  EXPECT_TRUE(rig.ptu.AwaitCompletion(Seconds(10)));
  EXPECT_NEAR(rig.clock->Now().count(), settled_s, 0.06);  // returns within one 50 ms slice of settling
  // Reported in whole steps: the nearest step to 90 degrees.
  const PanTiltPose at = rig.ptu.Position();
  EXPECT_NEAR(at.pan_rad / limits.pan_resolution_rad, std::round(at.pan_rad / limits.pan_resolution_rad), 1e-6);
  EXPECT_NEAR(at.pan_rad, 90 * kDeg, limits.pan_resolution_rad);
}

TEST(SimPanTilt, HaltStopsMidMove) {
  Rig rig;
  rig.ptu.MoveTo({-150 * kDeg, 0});
  rig.Run(1.0);
  rig.ptu.Halt();
  const double at_halt = rig.ptu.Position().pan_rad;
  EXPECT_TRUE(rig.ptu.AwaitCompletion(Seconds(5)));
  const double stopped = rig.ptu.Position().pan_rad;
  EXPECT_LT(stopped, at_halt);                 // braked, still going the same way
  EXPECT_GT(stopped, at_halt - 30 * kDeg);     // but stopped well short of the target
  rig.ptu.Close();
  EXPECT_THROW(rig.ptu.MoveTo({0, 0}), DriverError);
}

}  // namespace sim_simulation_test
}  // namespace robotd::drivers::sim
