// robotd-build-map: the topological map of a simulated world's named spots, as a robot would build
// it with `map.add_node` at each spot and `map.link` between spots it can drive between: a panorama
// per spot (the same sweep, registration and place features as the daemon), and a link between two
// spots when a robot-wide corridor between them is free of walls and objects.
//   robotd-build-map --world config/worlds/multi_room.toml --map data/map.rbtmap --png map.png
// Exit status: 0 done, 1 failure (world, acquisition, map), 2 usage error.
#include <CLI/CLI.hpp>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>

#include "core/tool_main.h"
#include "drivers/sim/renderer.h"
#include "navigation/map_render.h"
#include "navigation/panorama.h"
#include "navigation/panorama_acquisition.h"
#include "navigation/panorama_node.h"
#include "navigation/panorama_stitching.h"
#include "navigation/topological_map.h"
#include "tools/panorama/sim_rig.h"

namespace {

using namespace robotd;

// True when a body of `half_width_m` can travel the straight line from a to b: three rays (the
// centre line and both sides) at `height_m` above the floor meet nothing before b.
bool Traversable(const drivers::sim::World& world, const drivers::Pose2D& a, const drivers::Pose2D& b,
                 double half_width_m, double height_m) {
  const double dx = b.x_m - a.x_m, dy = b.y_m - a.y_m;
  const double length = std::hypot(dx, dy);
  if (length < 1e-6) return true;
  const double nx = -dy / length, ny = dx / length;
  for (const double side : {-half_width_m, 0.0, half_width_m}) {
    const cv::Point3d origin(a.x_m + side * nx, a.y_m + side * ny, height_m);
    if (drivers::sim::DistanceAlongRay(world, origin, cv::Vec3d(dx, dy, 0)) < length) return false;
  }
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Build the topological map of a simulated world's named spots"};
  std::string world_file, map_file, png;
  std::vector<std::string> only;
  navigation::PanoramaOptions panorama_options;
  navigation::PanoramaAcquisitionOptions acquisition_options;
  double max_link_m = 8, half_width_m = 0.3;
  bool replace = false;
  app.add_option("--world", world_file, "World file (TOML, docs/worlds.md)")->required()->check(CLI::ExistingFile);
  app.add_option("--map", map_file, "Map file to write (nodes of the same name are kept unless --replace)")
      ->required();
  app.add_option("--spots", only, "Only these spots (default: every spot of the world)");
  app.add_option("--detectors", panorama_options.detectors, "Place-feature detectors, e.g. M+HA+HE, D")
      ->capture_default_str();
  app.add_option("--max-link", max_link_m, "Longest link, metres")->capture_default_str();
  app.add_option("--half-width", half_width_m, "Half the robot's width for the free-corridor test, metres")
      ->capture_default_str();
  app.add_flag("--replace", replace, "Replace nodes that exist already");
  app.add_option("--png", png, "Also write a picture of the map");
  CLI11_PARSE(app, argc, argv);

  return robotd::RunTool("robotd-build-map", [&] {
    const auto world = std::make_shared<const drivers::sim::World>(drivers::sim::LoadWorld(world_file));
    std::vector<const drivers::sim::Spot*> spots;
    for (const drivers::sim::Spot& spot : world->spots) {
      if (only.empty() || std::find(only.begin(), only.end(), spot.name) != only.end())
        spots.push_back(&spot);
    }
    if (spots.empty()) throw std::invalid_argument("no spots to map in " + world_file);
    navigation::TopologicalMap map = navigation::TopologicalMap::LoadIfExists(map_file);
    for (const navigation::MapDamage& damage : map.damage()) {
      std::fprintf(stderr, "robotd-build-map: %s: %s: %s\n", map_file.c_str(), damage.node.c_str(),
                   damage.reason.c_str());
    }
    const double now_s =
        std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
    for (const drivers::sim::Spot* spot : spots) {
      if (map.Find(spot->name) && !replace) {
        std::printf("%-14s kept (already in the map)\n", spot->name.c_str());
        continue;
      }
      tools::panorama::SimRigOptions rig_options;
      rig_options.camera.noise_sigma_dn = 1.5;
      rig_options.simulation.start_pose = spot->pose;
      tools::panorama::SimRig rig(world, rig_options);
      const drivers::CameraInfo camera = rig.camera().Info();
      navigation::PanoramaAcquisition acquisition(rig.pan_tilt(), rig.frames(), rig.clock(), camera.focal_length_px,
                                                  camera.width_px, acquisition_options);
      navigation::PanoramaBuilder builder(camera.focal_length_px, acquisition.plan(), panorama_options);
      while (!acquisition.Done()) {
        acquisition.Step();
        if (std::optional<navigation::PanoramaShot> shot = acquisition.TakeNewShot()) builder.AddShot(*shot);
      }
      const navigation::Panorama panorama = builder.Finish();
      const navigation::StitchedPanorama stitched = navigation::StitchPanorama(panorama);
      // The spot's world pose stands in for the odometry of a robot that drove there.
      map.AddNode(navigation::NodeFromPanorama(spot->name, panorama, stitched.image, spot->pose, now_s,
                                               rig.simulation().TrueBasePose()),
                  true);
      std::printf("%-14s %5zu place features, %zu shots\n", spot->name.c_str(), panorama.signature.size(),
                  panorama.shots.size());
    }
    for (size_t i = 0; i < spots.size(); ++i) {
      for (size_t j = i + 1; j < spots.size(); ++j) {
        const drivers::Pose2D &a = spots[i]->pose, &b = spots[j]->pose;
        const double length = std::hypot(b.x_m - a.x_m, b.y_m - a.y_m);
        if (length > max_link_m || !Traversable(*world, a, b, half_width_m, 0.3)) continue;
        map.Link(spots[i]->name, spots[j]->name, length);
        std::printf("link %s -- %s  %.2f m\n", spots[i]->name.c_str(), spots[j]->name.c_str(), length);
      }
    }
    map.Save(map_file);
    std::printf("map %s: %zu nodes, %zu edges\n", map_file.c_str(), map.nodes().size(), map.edges().size());
    if (!png.empty()) {
      navigation::WriteMapPng(map, png);
      std::printf("wrote %s\n", png.c_str());
    }
  });
}
