// What goto needs of a map node: the home ALV stored with it (and recomputed when the options
// differ or the section is damaged), the homing feature subset, and the odometric approach between
// two nodes from their pose hints and the visual compass.
#include <gtest/gtest.h>

#include <cmath>

#include "navigation/node_homing.h"

namespace robotd::navigation {
namespace node_homing_test {

MapNode NodeWithFeatures() {
  MapNode node;
  node.name = "n";
  node.heading_rad = 0.3;
  node.signature.detectors = "M+D";
  for (int i = 0; i < 12; ++i) {
    PlaceFeature feature;
    feature.bearing_rad = WrapAngle(0.2 + i * 0.5);
    feature.elevation_rad = (i % 3 - 1) * 0.1;
    feature.detector = i < 8 ? perception::DetectorKind::kMser : perception::DetectorKind::kDoG;
    node.signature.features.push_back(feature);
    cv::Mat row = cv::Mat::zeros(1, perception::kSiftDimensions, CV_32F);
    row.at<float>(0, i) = 1;
    node.signature.descriptors.push_back(row);
  }
  return node;
}

TEST(NodeHomingTest, TheStoredHomeAlvIsUsedWhenItsOptionsMatch) {
  MapNode node = NodeWithFeatures();
  StoreHomeAlv(node, "M", AlvOptions{});
  ASSERT_NE(node.FindSection(kHomeAlvSection), nullptr);
  bool stored = false;
  const HomeAlv home = HomeAlvOfNode(node, "M", AlvOptions{}, &stored);
  EXPECT_TRUE(stored);
  EXPECT_EQ(home.alv.feature_count, 8);  // the MSER features only
  EXPECT_DOUBLE_EQ(home.heading_rad, 0.3);
  const HomeAlv direct = MakeHomeAlv(HomingFeatures(node.signature, "M"), node.heading_rad, AlvOptions{});
  EXPECT_NEAR(home.alv.vector[0], direct.alv.vector[0], 1e-12);
  EXPECT_NEAR(home.alv.vector[1], direct.alv.vector[1], 1e-12);
}

TEST(NodeHomingTest, OtherOptionsOrADamagedSectionAreRecomputed) {
  MapNode node = NodeWithFeatures();
  StoreHomeAlv(node, "M", AlvOptions{});
  bool stored = true;
  EXPECT_EQ(HomeAlvOfNode(node, "", AlvOptions{}, &stored).alv.feature_count, 12);
  EXPECT_FALSE(stored);
  AlvOptions lower;
  lower.filter = ElevationFilter::kLowerHalf;
  HomeAlvOfNode(node, "M", lower, &stored);
  EXPECT_FALSE(stored);
  node.SetSection(kHomeAlvSection, "garbage");
  EXPECT_EQ(HomeAlvOfNode(node, "M", AlvOptions{}, &stored).alv.feature_count, 8);
  EXPECT_FALSE(stored);
}

TEST(NodeHomingTest, TheApproachTurnsTowardsTheNextNodeInTheRobotsFrame) {
  MapNode a, b;
  a.pose_hint = {1, 1, M_PI / 2};  // node a faced north when its panorama was taken
  b.pose_hint = {3, 1, 0};         // b is 2 m east of a
  // The robot at a, turned 90 degrees left of a's heading (facing west): b is behind it.
  ApproachMove move = ApproachBetween(a, b, M_PI / 2);
  EXPECT_NEAR(move.distance_m, 2.0, 1e-12);
  EXPECT_NEAR(std::abs(move.turn_rad), M_PI, 1e-9);
  // Facing north as the node did: b is to the right.
  move = ApproachBetween(a, b, 0);
  EXPECT_NEAR(move.turn_rad, -M_PI / 2, 1e-9);
}

}  // namespace node_homing_test
}  // namespace robotd::navigation
