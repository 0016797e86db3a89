#include "drivers/sim/world.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace robotd::drivers::sim {
namespace {

// (Named apart from renderer.cc's copy: both may share a unity-build batch.)
double PanelDistance(cv::Point2d p, cv::Point2d a, cv::Point2d b) {
  const cv::Point2d ab = b - a;
  const double length2 = ab.dot(ab);
  double t = length2 > 0 ? (p - a).dot(ab) / length2 : 0.0;
  t = std::clamp(t, 0.0, 1.0);
  const cv::Point2d closest = a + ab * t;
  return std::hypot(p.x - closest.x, p.y - closest.y);
}

}  // namespace

const Spot* World::FindSpot(const std::string& spot_name) const {
  for (const Spot& spot : spots) {
    if (spot.name == spot_name) return &spot;
  }
  return nullptr;
}

int World::AddTexture(Texture texture) {
  textures.push_back(std::move(texture));
  return static_cast<int>(textures.size()) - 1;
}

std::optional<int> World::FindTexture(const std::string& texture_name) const {
  for (size_t i = 0; i < textures.size(); ++i) {
    if (textures[i].name == texture_name) return static_cast<int>(i);
  }
  return std::nullopt;
}

double ClearanceM(const World& world, cv::Point2d point, double height_m) {
  double nearest = std::numeric_limits<double>::infinity();
  for (const Panel& panel : world.panels) {
    if (!panel.obstacle || panel.bottom_m >= height_m || panel.top_m <= 0) continue;
    nearest = std::min(nearest, PanelDistance(point, panel.from, panel.to));
  }
  return nearest;
}

World MakeEmptyRoom(double width_m, double depth_m, double height_m) {
  World world;
  world.name = "empty room";
  world.ceiling_height_m = height_m;
  const int plaster = world.AddTexture(MakeTexture(
      "plaster", "procedural:plaster", MakeProceduralImage({ProceduralKind::kPlaster, {205, 215, 225}, 1, 256})));
  const int tiles = world.AddTexture(
      MakeTexture("tiles", "procedural:tiles", MakeProceduralImage({ProceduralKind::kTiles, {120, 130, 140}, 2, 256})));
  const int ceiling = world.AddTexture(
      MakeTexture("ceiling", "procedural:tiles", MakeProceduralImage({ProceduralKind::kTiles, {235, 235, 235}, 3, 256})));
  const cv::Point2d corners[4] = {{0, 0}, {width_m, 0}, {width_m, depth_m}, {0, depth_m}};
  for (int i = 0; i < 4; ++i) {
    Panel wall;
    // Listed counter-clockwise, so walking from -> to keeps the room on the left: the front face
    // (right side) looks out; walls are two-sided so the room still sees the texture.
    wall.from = corners[i];
    wall.to = corners[(i + 1) % 4];
    wall.bottom_m = 0;
    wall.top_m = height_m;
    wall.look = {plaster, true, 1.0, 1.0, 1.0};
    wall.owner = "wall";
    world.panels.push_back(wall);
  }
  world.floor = {tiles, true, 1.2, 1.2, 0.8};
  world.ceiling = {ceiling, true, 2.4, 2.4, 0.95};
  world.spots.push_back({"center", {width_m / 2, depth_m / 2, 0}});
  world.start_spot = "center";
  return world;
}

}  // namespace robotd::drivers::sim
