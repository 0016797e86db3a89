// Sweep plans: shots from one pan limit to the other with the asked overlap, the circle closed
// when lens and limits allow, the uncovered sector otherwise.
#include "navigation/sweep_plan.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

#include "support/error_of.h"

namespace robotd::navigation {
namespace sweep_plan_test {

constexpr double kDeg = M_PI / 180;

drivers::PanTiltLimits Ptu46() {
  drivers::PanTiltLimits limits;
  limits.pan_min_rad = -3090 * 185.1428 / 3600 * kDeg;  // -158.9 deg, the PTU-46 reset limits
  limits.pan_max_rad = 3090 * 185.1428 / 3600 * kDeg;
  limits.tilt_min_rad = -46 * kDeg;
  limits.tilt_max_rad = 31 * kDeg;
  return limits;
}

TEST(SweepPlan, DefaultLensOnThePtu46ClosesTheCircle) {
  const SweepPlan plan = PlanSweep(772.5, 640, Ptu46());
  EXPECT_NEAR(plan.field_of_view_rad / kDeg, 45.00, 0.01);
  EXPECT_TRUE(plan.closes_circle);
  EXPECT_DOUBLE_EQ(plan.uncovered_rad, 0);
  EXPECT_DOUBLE_EQ(plan.covered_from_rad, -M_PI);
  EXPECT_DOUBLE_EQ(plan.covered_to_rad, M_PI);
  ASSERT_GE(plan.pan_rad.size(), 2u);
  EXPECT_NEAR(plan.pan_rad.front(), Ptu46().pan_min_rad, 1e-12);
  EXPECT_NEAR(plan.pan_rad.back(), Ptu46().pan_max_rad, 1e-12);
  // Neighbours overlap by at least 30% of the field of view.
  for (size_t i = 1; i < plan.pan_rad.size(); ++i) {
    EXPECT_NEAR(plan.pan_rad[i] - plan.pan_rad[i - 1], plan.step_rad, 1e-12);
    EXPECT_LE(plan.step_rad, 0.7 * plan.field_of_view_rad + 1e-12);
  }
  EXPECT_EQ(plan.pan_rad.size(), 12u);  // ceil(317.8 / 31.5) + 1
}

TEST(SweepPlan, NarrowLensLeavesTheBackUncovered) {
  // A 25 deg lens: 317.8 + 25 < 360 leaves 17.2 deg behind the robot unseen.
  const double focal = 320 / std::tan(12.5 * kDeg);
  const SweepPlan plan = PlanSweep(focal, 640, Ptu46());
  EXPECT_FALSE(plan.closes_circle);
  EXPECT_NEAR(plan.uncovered_rad / kDeg, 360 - 2 * 158.9 - 25, 0.05);
  EXPECT_NEAR(plan.uncovered_from_rad / kDeg, 158.9 + 12.5, 0.05);
  EXPECT_NEAR(plan.uncovered_to_rad / kDeg, -158.9 - 12.5, 0.05);
  EXPECT_NEAR(plan.covered_from_rad, plan.uncovered_to_rad, 1e-12);
  EXPECT_NEAR(plan.covered_to_rad, plan.uncovered_from_rad, 1e-12);
  EXPECT_LE(plan.step_rad, 0.7 * 25 * kDeg + 1e-9);
}

TEST(SweepPlan, SmallerLimitsLeaveALargerGap) {
  drivers::PanTiltLimits limits = Ptu46();
  limits.pan_min_rad = -90 * kDeg;
  limits.pan_max_rad = 90 * kDeg;
  const SweepPlan plan = PlanSweep(772.5, 640, limits);
  EXPECT_FALSE(plan.closes_circle);
  EXPECT_NEAR(plan.uncovered_rad / kDeg, 360 - 180 - 45.00, 0.01);
  EXPECT_NEAR(plan.pan_rad.front(), -90 * kDeg, 1e-12);
  EXPECT_NEAR(plan.pan_rad.back(), 90 * kDeg, 1e-12);
  EXPECT_EQ(plan.pan_rad.size(), 7u);  // ceil(180 / 31.5) + 1
}

TEST(SweepPlan, WideLensUsesOnlyThePanACircleNeeds) {
  // 90 deg lens: 6 shots 60 deg apart close the circle within 300 deg, centred between the limits.
  const SweepPlan plan = PlanSweep(320, 640, Ptu46());
  EXPECT_TRUE(plan.closes_circle);
  ASSERT_EQ(plan.pan_rad.size(), 6u);
  EXPECT_NEAR(plan.step_rad / kDeg, 60, 1e-9);
  EXPECT_NEAR(plan.pan_rad.front() / kDeg, -150, 1e-9);
  EXPECT_NEAR(plan.pan_rad.back() / kDeg, 150, 1e-9);
}

TEST(SweepPlan, MoreOverlapMeansMoreShots) {
  SweepPlanOptions options;
  options.overlap_fraction = 0.5;
  const SweepPlan plan = PlanSweep(772.5, 640, Ptu46(), options);
  EXPECT_LE(plan.step_rad, 0.5 * plan.field_of_view_rad + 1e-12);
  EXPECT_GT(plan.pan_rad.size(), PlanSweep(772.5, 640, Ptu46()).pan_rad.size());
}

TEST(SweepPlan, FixedPanGivesOneShot) {
  drivers::PanTiltLimits limits = Ptu46();
  limits.pan_min_rad = limits.pan_max_rad = 0;
  const SweepPlan plan = PlanSweep(772.5, 640, limits);
  ASSERT_EQ(plan.pan_rad.size(), 1u);
  EXPECT_FALSE(plan.closes_circle);
  EXPECT_NEAR(plan.uncovered_rad, 2 * M_PI - plan.field_of_view_rad, 1e-12);
}

TEST(SweepPlan, BadInputsAreRejectedByName) {
  SweepPlanOptions options;
  options.overlap_fraction = 1.2;
  EXPECT_THAT(test_support::ErrorOf<std::invalid_argument>([&] { PlanSweep(772.5, 640, Ptu46(), options); }),
              ::testing::HasSubstr("SweepPlanOptions.overlap_fraction"));
  EXPECT_THROW(PlanSweep(0, 640, Ptu46()), std::invalid_argument);
  EXPECT_THROW(PlanSweep(772.5, 0, Ptu46()), std::invalid_argument);
  drivers::PanTiltLimits inverted = Ptu46();
  std::swap(inverted.pan_min_rad, inverted.pan_max_rad);
  EXPECT_THROW(PlanSweep(772.5, 640, inverted), std::invalid_argument);
  options = {};
  options.tilt_rad = 40 * kDeg;  // above the unit's +31 deg
  EXPECT_THROW(PlanSweep(772.5, 640, Ptu46(), options), std::invalid_argument);
}

}  // namespace sweep_plan_test
}  // namespace robotd::navigation
