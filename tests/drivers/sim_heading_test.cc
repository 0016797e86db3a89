#include "drivers/sim/sim_heading.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "support/angles.h"
#include "support/stepping_clock.h"
#include "tests/drivers/support/sim_test_support.h"

namespace robotd::drivers::sim {
namespace sim_heading_test {
using ::robotd::test_support::kDeg;

std::shared_ptr<Simulation> MakeSimulation(double yaw_rad) {
  SimulationOptions options;
  options.start_pose = {2, 2, yaw_rad};
  return std::make_shared<Simulation>(std::make_shared<const World>(MakeEmptyRoom(4, 4, 2.5)),
                                      std::make_shared<::robotd::test_support::SteppingClock>(), options);
}

TEST(SimHeading, WithoutNoiseReadsTheTrueYawWrapped) {
  SimHeading heading(MakeSimulation(190 * kDeg), {0, 0, 1});
  EXPECT_FALSE(heading.YawRad().has_value());  // closed
  heading.Open();
  ASSERT_TRUE(heading.YawRad().has_value());
  EXPECT_NEAR(*heading.YawRad(), -170 * kDeg, 1e-12);
  EXPECT_TRUE(heading.Health().connected);
}

TEST(SimHeading, NoiseAndBiasHaveTheConfiguredStatistics) {
  SimHeading heading(MakeSimulation(30 * kDeg), {2 * kDeg, 5 * kDeg, 7});
  heading.Open();
  double sum = 0, sum2 = 0;
  const int n = 4000;
  for (int i = 0; i < n; ++i) {
    const double error = *heading.YawRad() - 30 * kDeg;
    sum += error;
    sum2 += error * error;
  }
  const double mean = sum / n, sigma = std::sqrt(sum2 / n - mean * mean);
  EXPECT_NEAR(mean, 5 * kDeg, 0.2 * kDeg);
  EXPECT_NEAR(sigma, 2 * kDeg, 0.15 * kDeg);
}

}  // namespace sim_heading_test
}  // namespace robotd::drivers::sim
