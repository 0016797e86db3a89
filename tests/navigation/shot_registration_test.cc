// Registration of neighbouring shots with each of the three methods of ch. 3.1 forced in turn:
// textured shots register by features, shots whose features are missing by edges, shots without
// edges by the reported pan.
#include "navigation/shot_registration.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/imgproc.hpp>
#include <random>

#include "navigation/place_features.h"
#include "perception/features/detect_features.h"
#include "support/error_of.h"

namespace robotd::navigation {
namespace shot_registration_test {

constexpr double kFocal = 600;

// A wide synthetic scene: random filled shapes (texture for features) or thin lines (edges only).
cv::Mat Scene(bool textured, unsigned seed) {
  cv::Mat scene(480, 1400, CV_8UC1, cv::Scalar(110));
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> x(0, scene.cols), y(0, scene.rows), grey(0, 255), size(6, 40);
  if (textured) {
    for (int i = 0; i < 400; ++i) {
      const cv::Point centre(x(rng), y(rng));
      if (i % 2 == 0) {
        cv::circle(scene, centre, size(rng), cv::Scalar(grey(rng)), cv::FILLED);
      } else {
        cv::rectangle(scene, centre, centre + cv::Point(size(rng), size(rng)), cv::Scalar(grey(rng)),
                      cv::FILLED);
      }
    }
    cv::GaussianBlur(scene, scene, cv::Size(0, 0), 1.0);
  } else {
    for (int i = 0; i < 25; ++i) {
      cv::line(scene, {x(rng), y(rng)}, {x(rng), y(rng)}, cv::Scalar(grey(rng) > 127 ? 220 : 20), 2,
               cv::LINE_AA);
    }
  }
  return scene;
}

// A "projected shot" cut out of the scene at column `left` and row `top` (a full mask).
ProjectedShot Cut(const cv::Mat& scene, int left, int top) {
  ProjectedShot shot;
  cv::Mat bordered;
  cv::copyMakeBorder(scene, bordered, 20, 20, 0, 0, cv::BORDER_REPLICATE);
  shot.image = bordered(cv::Rect(left, 20 + top, 600, 440)).clone();
  shot.mask = cv::Mat(shot.image.size(), CV_8U, cv::Scalar(255));
  shot.focal_length_px = kFocal;
  shot.center_x_px = 299.5;
  shot.center_y_px = 219.5;
  return shot;
}

// Shot b sees the scene 180 px further left and 3 px lower: point_a = point_b + (180, -3).
struct Pair {
  ProjectedShot a, b;
};
Pair MakePair(bool textured) {
  const cv::Mat scene = Scene(textured, 7);
  return {Cut(scene, 400, 0), Cut(scene, 220, 3)};
}

perception::FeatureSet Features(const ProjectedShot& shot) {
  return DetectShotFeatures(shot, perception::ParseDetectorCombination("HE"), {});
}

TEST(ShotRegistration, TexturedShotsRegisterByFeatures) {
  const Pair pair = MakePair(true);
  // The unit reports 1.5 deg less than the truth: the features find the truth.
  const double reported = 180 / kFocal - 1.5 * M_PI / 180;
  const ShotRegistration r = RegisterShots(pair.a, Features(pair.a), pair.b, Features(pair.b), reported);
  EXPECT_EQ(r.method, RegistrationMethod::kFeatures);
  EXPECT_NEAR(r.tx_px, 180, 0.3);
  EXPECT_NEAR(r.ty_px, -3, 0.3);
  EXPECT_GE(r.feature_inliers, 8);
  EXPECT_NEAR(r.pan_rad(kFocal), 180 / kFocal, 1e-3);
  EXPECT_EQ(RegistrationMethodName(r.method), "features");
}

TEST(ShotRegistration, WithoutFeaturesTheEdgesRegister) {
  const Pair pair = MakePair(false);
  const double reported = 180 / kFocal + 1.0 * M_PI / 180;
  const ShotRegistration r = RegisterShots(pair.a, {}, pair.b, {}, reported);
  EXPECT_EQ(r.method, RegistrationMethod::kEdges);
  EXPECT_NEAR(r.tx_px, 180, 0.5);
  EXPECT_NEAR(r.ty_px, -3, 0.5);
  EXPECT_GE(r.edge_correlation, 0.35);
  EXPECT_EQ(RegistrationMethodName(r.method), "edges");
}

TEST(ShotRegistration, TooFewMatchesFallBackToEdges) {
  // Real features of an edges-only scene: too few to register, so the edge maps do it.
  const Pair pair = MakePair(false);
  ShotRegistrationOptions options;
  options.min_feature_inliers = 1000;
  const ShotRegistration r =
      RegisterShots(pair.a, Features(pair.a), pair.b, Features(pair.b), 180 / kFocal, options);
  EXPECT_EQ(r.method, RegistrationMethod::kEdges);
  EXPECT_NEAR(r.tx_px, 180, 0.5);
}

TEST(ShotRegistration, WithoutEdgesTheReportedPanIsUsed) {
  ProjectedShot blank = Cut(cv::Mat(480, 1400, CV_8UC1, cv::Scalar(128)), 0, 0);
  const double reported = 0.3;
  const ShotRegistration r = RegisterShots(blank, Features(blank), blank, Features(blank), reported);
  EXPECT_EQ(r.method, RegistrationMethod::kPanTilt);
  EXPECT_DOUBLE_EQ(r.tx_px, kFocal * reported);  // t_x = f phi
  EXPECT_DOUBLE_EQ(r.ty_px, 0);
  EXPECT_EQ(RegistrationMethodName(r.method), "ptu");
}

TEST(ShotRegistration, ARegistrationFarFromTheReportedPanIsRefused) {
  // The unit reports 10 deg more than the scene shows: beyond max_pan_disagreement_rad, so neither
  // features nor edges may claim a match, and the reported pan stands.
  const Pair pair = MakePair(true);
  const double reported = 180 / kFocal + 10 * M_PI / 180;
  const ShotRegistration r = RegisterShots(pair.a, Features(pair.a), pair.b, Features(pair.b), reported);
  EXPECT_EQ(r.method, RegistrationMethod::kPanTilt);
}

TEST(ShotRegistration, OptionsAreChecked) {
  ShotRegistrationOptions options;
  options.min_edge_correlation = 0;
  EXPECT_THAT(test_support::CheckErrorOf(options),
              ::testing::HasSubstr("ShotRegistrationOptions.min_edge_correlation"));
}

}  // namespace shot_registration_test
}  // namespace robotd::navigation
