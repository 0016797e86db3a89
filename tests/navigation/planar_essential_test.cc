#include "navigation/planar_essential.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "navigation/place_signature.h"
#include "support/error_of.h"

namespace robotd::navigation {
namespace planar_essential_test {

// A scene of points 1-8 m around the reference camera, 1 m below to 1.5 m above it, seen from the
// reference (origin) and from a query at `position` (reference frame) turned by `yaw_rad`.
struct Scene {
  std::vector<BearingCorrespondence> correspondences;
  std::vector<cv::Vec3d> points;
};

cv::Matx33d Ry(double yaw_rad) {
  const double c = std::cos(yaw_rad), s = std::sin(yaw_rad);
  return {c, 0, s, 0, 1, 0, -s, 0, c};
}

Scene MakeScene(int count, double yaw_rad, const cv::Vec3d& position, double noise_rad, uint64_t seed) {
  std::mt19937_64 random(seed);
  std::uniform_real_distribution<double> bearing(-M_PI, M_PI), range(1, 8), height(-1, 1.5);
  std::normal_distribution<double> noise(0, noise_rad);
  Scene scene;
  const cv::Matx33d rotation_t = Ry(yaw_rad).t();
  while (static_cast<int>(scene.points.size()) < count) {
    const double b = bearing(random), r = range(random);
    const cv::Vec3d point(r * std::sin(b), height(random), r * std::cos(b));
    const cv::Vec3d in_query = rotation_t * (point - position);
    if (cv::norm(in_query) < 0.5) continue;
    auto to_cylinder = [&](const cv::Vec3d& v) {
      // Perturb bearing and elevation as a feature detector would.
      const double bearing_rad = std::atan2(v[0], v[2]) + noise(random);
      const double elevation_rad = std::atan2(v[1], std::hypot(v[0], v[2])) + noise(random);
      return CylinderPoint(bearing_rad, elevation_rad);
    };
    scene.points.push_back(point);
    scene.correspondences.push_back({to_cylinder(point), to_cylinder(in_query)});
  }
  return scene;
}

cv::Vec3d Position(double distance_m, double direction_rad) {
  return {distance_m * std::sin(direction_rad), 0, distance_m * std::cos(direction_rad)};
}

double AngleError(double a, double b) { return std::abs(WrapAngle(a - b)); }

TEST(PlanarEssentialTest, MatrixHasTheFormOfEq32AndSatisfiesTheConstraint) {
  const PlanarMotion motion{0.7, -2.1};
  const cv::Matx33d e = PlanarEssentialFromMotion(motion);
  for (int i : {0, 2})
    for (int j : {0, 2}) EXPECT_EQ(e(i, j), 0);
  EXPECT_EQ(e(1, 1), 0);
  const Scene scene = MakeScene(30, motion.yaw_rad, Position(1.5, motion.translation_direction_rad), 0, 1);
  for (const auto& c : scene.correspondences) {
    EXPECT_NEAR(c.reference.dot(e * c.query), 0, 1e-9);
    EXPECT_NEAR(EpipolarAngularError(e, c), 0, 1e-9);
  }
  const PlanarMotion back = PlanarMotionFromEssential(e);
  EXPECT_NEAR(back.yaw_rad, motion.yaw_rad, 1e-12);
  EXPECT_NEAR(back.translation_direction_rad, motion.translation_direction_rad, 1e-12);
  // The sign of E turns the translation by pi and keeps the yaw.
  const PlanarMotion flipped = PlanarMotionFromEssential(-e);
  EXPECT_NEAR(AngleError(flipped.yaw_rad, motion.yaw_rad), 0, 1e-12);
  EXPECT_NEAR(AngleError(flipped.translation_direction_rad, motion.translation_direction_rad + M_PI), 0,
              1e-12);
}

TEST(PlanarEssentialTest, FourPointsRecoverAKnownMotion) {
  for (const PlanarMotion truth :
       {PlanarMotion{0.3, 1.0}, PlanarMotion{-2.5, -0.4}, PlanarMotion{3.0, 2.9}}) {
    const Scene scene = MakeScene(4, truth.yaw_rad, Position(2.0, truth.translation_direction_rad), 0, 7);
    const auto e = SolvePlanarEssential(scene.correspondences);
    ASSERT_TRUE(e.has_value());
    const PlanarMotion motion = DisambiguateTranslation(PlanarMotionFromEssential(*e), scene.correspondences);
    EXPECT_NEAR(AngleError(motion.yaw_rad, truth.yaw_rad), 0, 1e-9);
    EXPECT_NEAR(AngleError(motion.translation_direction_rad, truth.translation_direction_rad), 0, 1e-9);
    // The expected matrix up to scale and sign.
    const cv::Matx33d expected = PlanarEssentialFromMotion(truth);
    const double sign = (*e)(0, 1) * expected(0, 1) > 0 ? 1 : -1;
    EXPECT_LT(cv::norm(*e * sign - expected), 1e-9);
  }
}

TEST(PlanarEssentialTest, CheiralityPicksTheTranslationSign) {
  const PlanarMotion truth{0.2, 0.9};
  const Scene scene = MakeScene(40, truth.yaw_rad, Position(1.0, truth.translation_direction_rad), 0, 3);
  const PlanarMotion wrong{truth.yaw_rad, WrapAngle(truth.translation_direction_rad + M_PI)};
  EXPECT_NEAR(DisambiguateTranslation(wrong, scene.correspondences).translation_direction_rad,
              truth.translation_direction_rad, 1e-12);
  EXPECT_NEAR(DisambiguateTranslation(truth, scene.correspondences).translation_direction_rad,
              truth.translation_direction_rad, 1e-12);
}

TEST(PlanarEssentialTest, DegenerateInputIsRejected) {
  const Scene scene = MakeScene(10, 0.4, Position(1.0, 0.5), 0, 5);
  std::vector<BearingCorrespondence> three(scene.correspondences.begin(), scene.correspondences.begin() + 3);
  EXPECT_FALSE(SolvePlanarEssential(three).has_value());
  // Every point on the horizon: eq. 3.4 has only zero rows.
  std::vector<BearingCorrespondence> horizon;
  for (double b : {0.1, 1.2, 2.3, -1.9, -0.7})
    horizon.push_back({CylinderPoint(b, 0), CylinderPoint(b + 0.3, 0)});
  EXPECT_FALSE(SolvePlanarEssential(horizon).has_value());
  // One correspondence four times: rank 1.
  std::vector<BearingCorrespondence> repeated(4, scene.correspondences[0]);
  EXPECT_FALSE(SolvePlanarEssential(repeated).has_value());
  std::vector<BearingCorrespondence> with_nan(scene.correspondences.begin(),
                                              scene.correspondences.begin() + 5);
  with_nan[2].query[1] = std::nan("");
  EXPECT_FALSE(SolvePlanarEssential(with_nan).has_value());
  EXPECT_FALSE(SolveEightPointEssential(three).has_value());
  EXPECT_FALSE(
      SolveEightPointEssential(std::vector<BearingCorrespondence>(9, scene.correspondences[1])).has_value());
}

TEST(PlanarEssentialTest, PureRotationStillGivesTheYaw) {
  const Scene scene = MakeScene(6, -1.3, cv::Vec3d(0, 0, 0), 0, 11);
  const auto e = SolvePlanarEssential(scene.correspondences);
  ASSERT_TRUE(e.has_value());
  EXPECT_NEAR(AngleError(PlanarMotionFromEssential(*e).yaw_rad, -1.3), 0, 1e-9);
}

TEST(PlanarEssentialTest, EightPointRecoversPlanarMotion) {
  const PlanarMotion truth{-0.8, 2.0};
  const Scene scene = MakeScene(20, truth.yaw_rad, Position(1.2, truth.translation_direction_rad), 0, 13);
  const auto e = SolveEightPointEssential(scene.correspondences);
  ASSERT_TRUE(e.has_value());
  for (const auto& c : scene.correspondences) EXPECT_LT(EpipolarAngularError(*e, c), 1e-9);
  const PlanarMotion motion = DecomposeGeneralEssential(*e, scene.correspondences);
  EXPECT_NEAR(AngleError(motion.yaw_rad, truth.yaw_rad), 0, 1e-9);
  EXPECT_NEAR(AngleError(motion.translation_direction_rad, truth.translation_direction_rad), 0, 1e-9);
}

// Inliers from the scene (with detector noise) mixed with random pairs of bearings.
std::vector<BearingCorrespondence> WithOutliers(const Scene& scene, int outliers, uint64_t seed) {
  std::mt19937_64 random(seed);
  std::uniform_real_distribution<double> bearing(-M_PI, M_PI), elevation(-0.4, 0.4);
  std::vector<BearingCorrespondence> all = scene.correspondences;
  for (int i = 0; i < outliers; ++i) {
    all.push_back({CylinderPoint(bearing(random), elevation(random)),
                   CylinderPoint(bearing(random), elevation(random))});
  }
  std::shuffle(all.begin(), all.end(), random);
  return all;
}

TEST(PlanarEssentialTest, RansacFindsTheMotionAmongOutliers) {
  const PlanarMotion truth{1.1, -2.6};
  const Scene scene = MakeScene(60, truth.yaw_rad, Position(1.5, truth.translation_direction_rad), 0.001, 17);
  // 60% outliers for the 4-point solver; the 8-point one needs 0.4^8 more samples than exist, so
  // it gets 30% (its minimal samples are also noisier: 8 points fit 5 degrees of freedom).
  for (EssentialSolver solver : {EssentialSolver::kPlanarFourPoint, EssentialSolver::kEightPoint}) {
    const bool four = solver == EssentialSolver::kPlanarFourPoint;
    const auto all = WithOutliers(scene, four ? 90 : 26, 19);
    EssentialRansacOptions options;
    options.solver = solver;
    options.max_iterations = four ? 500 : 5000;
    const EssentialRansacResult result = EstimateEssentialRansac(all, options);
    ASSERT_TRUE(result.found) << "solver " << static_cast<int>(solver) << " iterations " << result.iterations;
    EXPECT_GE(result.inliers.size(), four ? 55u : 45u)
        << static_cast<int>(solver);        // most true correspondences
    EXPECT_LE(result.inliers.size(), 66u);  // and few of the random ones
    EXPECT_LT(AngleError(result.motion.yaw_rad, truth.yaw_rad), four ? 0.01 : 0.03);
    EXPECT_LT(AngleError(result.motion.translation_direction_rad, truth.translation_direction_rad),
              four ? 0.05 : 0.15);
  }
}

TEST(PlanarEssentialTest, RansacIsRepeatableAndRejectsPureOutliers) {
  const Scene scene = MakeScene(40, 0.5, Position(1.0, 0.3), 0.001, 23);
  const auto all = WithOutliers(scene, 40, 29);
  const auto a = EstimateEssentialRansac(all);
  const auto b = EstimateEssentialRansac(all);
  EXPECT_EQ(a.inliers, b.inliers);
  EXPECT_EQ(a.iterations, b.iterations);
  const auto noise = WithOutliers(Scene{}, 200, 31);
  EssentialRansacOptions options;
  options.min_inliers = 20;
  EXPECT_FALSE(EstimateEssentialRansac(noise, options).found);
}

TEST(PlanarEssentialTest, OptionsAreChecked) {
  EssentialRansacOptions options;
  options.inlier_threshold_rad = 0;
  EXPECT_THROW(options.Check(), std::invalid_argument);
  options = {};
  options.confidence = 1;
  EXPECT_THAT(test_support::ErrorOf<std::invalid_argument>([&] { options.Check(); }),
              ::testing::HasSubstr("EssentialRansacOptions.confidence"));
  EXPECT_THROW(EstimateEssentialRansac({}, options), std::invalid_argument);
}

}  // namespace planar_essential_test
}  // namespace robotd::navigation
