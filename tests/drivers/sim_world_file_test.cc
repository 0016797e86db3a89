// World files: walls with doors, posters, boxes, desks, spots; errors that name file:line:key;
// missing photographs fall back to procedural textures; the shipped worlds load and their spots
// are reachable places (clear of obstacles).
#include <gtest/gtest.h>

#include <filesystem>
#include <numbers>

#include "core/config_reader.h"
#include "drivers/sim/renderer.h"
#include "drivers/sim/world_file.h"
#include "support/angles.h"

namespace robotd::drivers::sim {
namespace sim_world_file_test {
using ::robotd::test_support::kDeg;

const char* kSmallWorld = R"(
name = "test"
ceiling_height_m = 2.5
[textures.plain]
procedural = "plaster"
color = [200, 200, 200]
[textures.photo]
file = "no/such/photo.png"
procedural = "blobs"
[[walls]]
points = [[0, 0], [6, 0], [6, 4], [0, 4]]
closed = true
texture = "plain"
doors = [{ at_m = 3.0, width_m = 1.0, height_m = 2.0 }]
[[posters]]
texture = "photo"
from = [1, 4]
to = [2, 4]
bottom_m = 1.0
[[boxes]]
texture = "plain"
center = [4, 2]
size_m = [0.4, 0.4, 0.5]
[[desks]]
texture = "plain"
center = [1.5, 1.5]
size_m = [1.2, 0.6]
[[spots]]
name = "middle"
position = [3, 2]
yaw_deg = 90
)";

TEST(SimWorldFile, BuildsPanelsSlabsAndSpots) {
  const World world = ParseWorld(kSmallWorld, "small.toml", ".");
  EXPECT_EQ(world.name, "test");
  EXPECT_DOUBLE_EQ(world.ceiling_height_m, 2.5);
  // 4 walls, the south one cut by the door into 2 pieces plus a lintel above the door.
  int lintels = 0, walls = 0;
  for (const Panel& panel : world.panels) {
    if (panel.owner != "walls[0]") continue;
    ++walls;
    if (panel.bottom_m > 0) {
      ++lintels;
      EXPECT_DOUBLE_EQ(panel.bottom_m, 2.0);
      EXPECT_NEAR(cv::norm(panel.to - panel.from), 1.0, 1e-9);
    }
  }
  EXPECT_EQ(walls, 6);
  EXPECT_EQ(lintels, 1);
  // Box: 4 sides + lid; desk: top (4 edges + 2 faces) and 4 legs of 4 sides + lid each.
  EXPECT_EQ(world.slabs.size(), 1u + 2u + 4u);
  ASSERT_NE(world.FindSpot("middle"), nullptr);
  EXPECT_NEAR(world.FindSpot("middle")->pose.theta_rad, 90 * kDeg, 1e-12);
  EXPECT_EQ(world.start_spot, "middle");
}

TEST(SimWorldFile, DoorIsAGapTheCameraSeesThrough) {
  const World world = ParseWorld(kSmallWorld, "small.toml", ".");
  // Through the door (x = 3, y = 0) the ray leaves the room; beside it, it hits the wall.
  EXPECT_TRUE(std::isinf(DistanceAlongRay(world, {3, 2, 1.0}, {0, -1, 0.0})));
  EXPECT_NEAR(DistanceAlongRay(world, {2, 2, 1.0}, {0, -1, 0}), 2.0, 1e-9);
  // Above the door the lintel closes it.
  EXPECT_NEAR(DistanceAlongRay(world, {3, 2, 2.2}, {0, -1, 0}), 2.0, 1e-9);
}

TEST(SimWorldFile, MissingPhotoFallsBackToProceduralTexture) {
  const World world = ParseWorld(kSmallWorld, "small.toml", ".");
  const std::optional<int> photo = world.FindTexture("photo");
  ASSERT_TRUE(photo.has_value());
  EXPECT_EQ(world.textures[*photo].source, "procedural:blobs");
  EXPECT_FALSE(world.textures[*photo].levels.empty());
}

// A short file must not ask for gigabytes of textures (fuzz/world_file_fuzzer's concern).
TEST(SimWorldFile, AtMost256Textures) {
  std::string text;
  for (int i = 0; i < 257; ++i) text += "[textures.t" + std::to_string(i) + "]\nprocedural = \"solid\"\nsize_px = 8\n";
  try {
    ParseWorld(text, "many.toml", ".");
    ADD_FAILURE() << "257 textures accepted";
  } catch (const ConfigError& error) {
    EXPECT_NE(std::string(error.what()).find("257 textures, at most 256"), std::string::npos) << error.what();
    EXPECT_NE(std::string(error.what()).find("many.toml"), std::string::npos) << error.what();
  }
}

TEST(SimWorldFile, PhotoTexturesLoadFromRelativeAndAbsolutePaths) {
  const std::filesystem::path data(ROBOTD_OPENCV_DATA_DIR);
  if (!std::filesystem::exists(data / "box.png")) GTEST_SKIP() << "opencv-doc photos not installed";
  const std::string text = "[textures.box]\nfile = \"box.png\"\n[textures.abs]\nfile = \"" + (data / "box.png").string() +
                           "\"\n[[walls]]\npoints = [[0, 0], [1, 0]]\ntexture = \"box\"\n";
  const World world = ParseWorld(text, "photos.toml", data);
  EXPECT_EQ(world.textures[*world.FindTexture("box")].source, (data / "box.png").string());
  EXPECT_EQ(world.textures[*world.FindTexture("abs")].source, (data / "box.png").string());
}

void ExpectError(const std::string& text, const std::string& fragment) {
  try {
    ParseWorld(text, "bad.toml", ".");
    ADD_FAILURE() << "no error for:\n" << text;
  } catch (const ConfigError& error) {
    EXPECT_NE(std::string(error.what()).find(fragment), std::string::npos) << error.what();
  }
}

TEST(SimWorldFile, ErrorsNameFileLineAndKey) {
  ExpectError("[[walls]]\npoints = [[0, 0]]\ntexture = \"x\"\n", "bad.toml:2:");
  ExpectError("[[walls]]\npoints = [[0, 0]]\ntexture = \"x\"\n", "walls[0].points: needs at least 2 points");
  ExpectError("[[walls]]\npoints = [[0, 0], [1, 0]]\ntexture = \"nope\"\n", "walls[0].texture: no texture named \"nope\"");
  ExpectError("ceiling_height_m = -1\n", "bad.toml:1:");
  ExpectError("ceiling_height_m = -1\n", "ceiling_height_m: must be in [0.5, 50], got -1");
  ExpectError("colour = 3\n", "colour: unknown key");
  ExpectError("[textures.t]\nprocedural = \"marble\"\n", "textures.t.procedural: no procedural texture named \"marble\"");
  ExpectError("[[spots]]\nname = \"a\"\nposition = [0, 0]\n[[spots]]\nname = \"a\"\nposition = [1, 0]\n", "defined twice");
  ExpectError("start_spot = \"nowhere\"\n", "start_spot: no spot named \"nowhere\"");
  ExpectError("name = \n", "bad.toml:1:");
}

TEST(SimWorldFile, ShippedWorldsLoadWithSpotsClearOfObstacles) {
  const std::filesystem::path worlds = std::filesystem::path(ROBOTD_SOURCE_DIR) / "config" / "worlds";
  int count = 0;
  World multi;
  for (const char* name : {"square_room.toml", "lab.toml", "corridor.toml", "multi_room.toml"}) {
    SCOPED_TRACE(name);
    World world = LoadWorld(worlds / name);
    ++count;
    EXPECT_FALSE(world.spots.empty());
    EXPECT_NE(world.FindSpot(world.start_spot), nullptr);
    for (const Spot& spot : world.spots) {
      // A Pioneer 2-AT (0.30 m collision circle) stands there without touching anything.
      EXPECT_GT(ClearanceM(world, {spot.pose.x_m, spot.pose.y_m}, 0.5), 0.30) << spot.name;
    }
    if (std::string(name) == "multi_room.toml") multi = std::move(world);
  }
  EXPECT_EQ(count, 4);
  // The default world has several rooms joined by a corridor, each with a named spot.
  for (const char* spot : {"office", "lab", "kitchen", "library", "corridor_west", "corridor_east"}) {
    EXPECT_NE(multi.FindSpot(spot), nullptr) << spot;
  }
}

}  // namespace sim_world_file_test
}  // namespace robotd::drivers::sim
