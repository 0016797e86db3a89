// Localization end to end in the simulated multi-room world: panoramas acquired with the
// simulated PTU and camera (panorama_acquisition.h, the sweep the daemon runs), a topological map
// file of three rooms, its vocabulary stored beside it, and a query taken away from a node at
// another heading. Shots are 320 x 240 (45 degrees) to keep the test short.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <memory>

#include "support/temp_dir.h"
#include "drivers/sim/camera_mount.h"
#include "navigation/localization_map.h"
#include "navigation/panorama.h"
#include "tools/panorama/sim_rig.h"

namespace robotd::navigation {
namespace localization_sim_test {

PlaceSignature Acquire(const std::shared_ptr<const drivers::sim::World>& world, const drivers::Pose2D& pose) {
  tools::panorama::SimRigOptions rig_options;
  rig_options.simulation.start_pose = pose;
  rig_options.camera.render.width_px = 320;
  rig_options.camera.render.height_px = 240;
  rig_options.camera.render.focal_length_px = 386.25;
  tools::panorama::SimRig rig(world, rig_options);
  const drivers::CameraInfo camera = rig.camera().Info();
  PanoramaAcquisition acquisition(rig.pan_tilt(), rig.frames(), rig.clock(), camera.focal_length_px,
                                  camera.width_px);
  PanoramaBuilder builder(camera.focal_length_px, acquisition.plan());
  while (!acquisition.Done()) {
    acquisition.Step();
    if (auto shot = acquisition.TakeNewShot()) builder.AddShot(*shot);
  }
  return builder.Finish().signature;
}

TEST(LocalizationSimTest, MapFileOfThreeRoomsLocalizesAQueryAndGivesTheYaw) {
  const auto world = std::make_shared<const drivers::sim::World>(
      drivers::sim::LoadWorld(std::filesystem::path(ROBOTD_SOURCE_DIR) / "config/worlds/multi_room.toml"));
  test_support::TempDir dir;
  const auto map_file = dir / "map.rbdmap";
  TopologicalMap map;
  for (const char* spot : {"office", "lab", "kitchen"}) {
    MapNode node;
    node.name = spot;
    node.heading_rad = tools::panorama::SpotPose(*world, spot).theta_rad;
    node.signature = Acquire(world, tools::panorama::SpotPose(*world, spot));
    ASSERT_GT(node.signature.size(), 300u) << spot;
    map.AddNode(std::move(node));
  }
  map.Save(map_file);

  // 0.8 m north of the lab node, turned 100 degrees.
  const drivers::Pose2D lab = tools::panorama::SpotPose(*world, "lab");
  const drivers::Pose2D query_pose{lab.x_m, lab.y_m + 0.8, lab.theta_rad + 100 * M_PI / 180};
  const PlaceSignature query = Acquire(world, query_pose);

  const TopologicalMap loaded = TopologicalMap::Load(map_file);
  std::string problem;
  EXPECT_EQ(LoadPlaceVocabulary(map_file, &problem), nullptr);
  EXPECT_NE(problem.find("no vocabulary"), std::string::npos);
  Localizer localizer(MapPlacesOf(loaded), nullptr);
  const LocalizationResult first = localizer.Localize(query);
  EXPECT_FALSE(first.reranked);
  EXPECT_EQ(first.node_name, "lab");
  EXPECT_FALSE(first.warnings.empty());
  localizer.RebuildVocabulary();
  SavePlaceVocabulary(*localizer.vocabulary(), map_file);

  const Localizer again(MapPlacesOf(TopologicalMap::Load(map_file)), LoadPlaceVocabulary(map_file));
  EXPECT_TRUE(again.vocabulary_current());
  const LocalizationResult result = again.Localize(query);
  EXPECT_TRUE(result.reranked);
  EXPECT_TRUE(result.warnings.empty());
  ASSERT_EQ(result.node_name, "lab");
  EXPECT_GT(result.inliers, 2 * result.runner_up_inliers);
  EXPECT_GT(result.confidence, 0.5);
  EXPECT_LT(std::abs(WrapAngle(result.yaw_rad - 100 * M_PI / 180)), 2 * M_PI / 180);
  // Panoramas are taken about the pan axis, 0.10 m in front of the base centre (CameraMount), so
  // the true baseline runs between the two pan axes: 8 degrees left of the node's heading here.
  const drivers::sim::CameraMount mount;
  auto pan_axis = [&](const drivers::Pose2D& p) {
    return cv::Point2d(p.x_m + mount.axes_m.x * std::cos(p.theta_rad),
                       p.y_m + mount.axes_m.x * std::sin(p.theta_rad));
  };
  const cv::Point2d baseline = pan_axis(query_pose) - pan_axis(lab);
  const double true_direction = WrapAngle(std::atan2(baseline.y, baseline.x) - lab.theta_rad);
  EXPECT_LT(std::abs(WrapAngle(result.translation_direction_rad - true_direction)), 12 * M_PI / 180)
      << result.translation_direction_rad << " vs " << true_direction;

  // A damaged vocabulary file is reported and the localizer falls back to every node.
  {
    std::ofstream damage(PlaceVocabularyDatabaseFile(map_file), std::ios::binary | std::ios::trunc);
    damage << "garbage";
  }
  EXPECT_EQ(LoadPlaceVocabulary(map_file, &problem), nullptr);
  EXPECT_NE(problem.find("unusable vocabulary"), std::string::npos);
}

}  // namespace localization_sim_test
}  // namespace robotd::navigation
