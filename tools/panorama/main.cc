// robotd-panorama: takes a panorama with the simulated PTU and camera in a world file, prints its
// shots, registrations and timings, writes the stitched image and optionally adds it to a map.
//   robotd-panorama --world config/worlds/square_room.toml --spot center --output pano.png
//   robotd-panorama --world ... --pose 2.0 1.7 90 --map map.rbd --add-node center --map-png map.png
// Angles in degrees. Exit status: 0 done, 1 failure (world, acquisition, map), 2 usage error.

#include <CLI/CLI.hpp>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <opencv2/imgcodecs.hpp>

#include "core/heap_settings.h"
#include "core/tool_main.h"
#include "navigation/map_render.h"
#include "navigation/panorama.h"
#include "navigation/panorama_acquisition.h"
#include "navigation/panorama_node.h"
#include "navigation/panorama_stitching.h"
#include "navigation/topological_map.h"
#include "tools/panorama/sim_rig.h"

int main(int argc, char** argv) {
  using namespace robotd;
  constexpr double kDeg = M_PI / 180;
  CLI::App app{"Take a panorama in a simulated world (thesis ch. 3.1)"};
  std::string world_file, spot, output, map_file, node_name, map_png, link_to;
  std::vector<double> pose;
  navigation::PanoramaOptions panorama_options;
  navigation::PanoramaAcquisitionOptions acquisition_options;
  tools::panorama::SimRigOptions rig_options;
  rig_options.camera.noise_sigma_dn = 1.5;
  bool replace = false, no_parallax = false;
  double overlap = acquisition_options.sweep.overlap_fraction;
  app.add_option("--world", world_file, "World file (TOML, docs/worlds.md)")
      ->required()
      ->check(CLI::ExistingFile);
  auto* pose_option =
      app.add_option("--pose", pose, "Base pose X Y THETA (metres, metres, degrees)")->expected(3);
  app.add_option("--spot", spot, "A named spot of the world instead of --pose (default: the start spot)")
      ->excludes(pose_option);
  app.add_option("--output,-o", output, "Stitched panorama to write (.png)");
  app.add_option("--detectors", panorama_options.detectors,
                 "Place-feature detectors, e.g. M+HA+HE, D, M+HA+HE+D");
  app.add_option("--overlap", overlap, "Overlap of neighbouring shots (fraction of the field of view)");
  app.add_option("--focal", rig_options.camera.render.focal_length_px, "Camera focal length, pixels")
      ->check(CLI::Range(50.0, 1e4));
  app.add_option("--time-scale", rig_options.time_scale,
                 "Simulated seconds per real second; 0 (default) runs as fast as the CPU allows");
  app.add_flag("--no-parallax", no_parallax,
               "Put the optical centre on the pan axis (no parallax between shots)");
  app.add_option("--map", map_file, "Map file to add the panorama to (created when missing)");
  app.add_option("--add-node", node_name, "Name of the node to add (needs --map)");
  app.add_flag("--replace", replace, "Replace a node of the same name");
  app.add_option("--link-to", link_to, "Also link the new node to this node (length from the pose hints)");
  app.add_option("--map-png", map_png, "Write a picture of the map (needs --map)");
  CLI11_PARSE(app, argc, argv);
  // As the daemon does.
  robotd::KeepImageBuffersInHeap();
  if ((!node_name.empty() || !map_png.empty() || !link_to.empty()) && map_file.empty()) {
    std::cerr << "robotd-panorama: --add-node, --link-to and --map-png need --map\n";
    return 2;
  }
  acquisition_options.sweep.overlap_fraction = overlap;

  return robotd::RunTool("robotd-panorama", [&] {
    const auto world = std::make_shared<const drivers::sim::World>(drivers::sim::LoadWorld(world_file));
    if (!spot.empty()) {
      rig_options.simulation.start_pose = tools::panorama::SpotPose(*world, spot);
    } else if (pose.size() == 3) {
      rig_options.simulation.start_pose = {pose[0], pose[1], pose[2] * kDeg};
    } else if (!world->start_spot.empty()) {
      rig_options.simulation.start_pose = tools::panorama::SpotPose(*world, world->start_spot);
    }
    if (no_parallax) rig_options.simulation.mount.optical_forward_m = 0;
    tools::panorama::SimRig rig(world, rig_options);
    const drivers::CameraInfo camera = rig.camera().Info();
    const auto wall_start = std::chrono::steady_clock::now();
    navigation::PanoramaAcquisition acquisition(rig.pan_tilt(), rig.frames(), rig.clock(),
                                                camera.focal_length_px, camera.width_px, acquisition_options);
    navigation::PanoramaBuilder builder(camera.focal_length_px, acquisition.plan(), panorama_options);
    const navigation::SweepPlan& plan = acquisition.plan();
    std::printf("sweep: %zu shots, %.1f deg apart, field of view %.1f deg, %s\n", plan.pan_rad.size(),
                plan.step_rad / kDeg, plan.field_of_view_rad / kDeg,
                plan.closes_circle ? "closes the circle"
                                   : ("uncovered " + std::to_string(plan.uncovered_from_rad / kDeg) + " .. " +
                                      std::to_string(plan.uncovered_to_rad / kDeg) + " deg")
                                         .c_str());
    while (!acquisition.Done()) {
      acquisition.Step();
      if (std::optional<navigation::PanoramaShot> shot = acquisition.TakeNewShot()) builder.AddShot(*shot);
    }
    navigation::Panorama panorama = builder.Finish();
    const navigation::StitchedPanorama stitched = navigation::StitchPanorama(panorama);
    const double wall_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();

    for (size_t i = 0; i < panorama.shots.size(); ++i) {
      const navigation::PanoramaShot& shot = panorama.shots[i];
      std::printf("shot %2zu: pan %8.2f deg (commanded %8.2f), t = %6.2f s, %4zu features, gain %.3f\n",
                  i + 1, shot.ptu.pan_rad / kDeg, shot.commanded_pan_rad / kDeg, shot.timestamp.count(),
                  panorama.shot_features[i].size(), stitched.gains[i]);
    }
    for (size_t i = 0; i < panorama.registrations.size(); ++i) {
      const navigation::ShotRegistration& r = panorama.registrations[i];
      std::printf(
          "pair %2zu-%-2zu: %-8s pan %7.3f deg (unit reports %7.3f, diff %+6.3f), ty %+5.1f px, "
          "%d/%d inliers, edge peak %.2f\n",
          i + 1, i + 2, std::string(navigation::RegistrationMethodName(r.method)).c_str(),
          r.pan_rad(panorama.focal_length_px) / kDeg, r.reported_pan_rad / kDeg,
          (r.pan_rad(panorama.focal_length_px) - r.reported_pan_rad) / kDeg, r.ty_px, r.feature_inliers,
          r.feature_matches, r.edge_correlation);
    }
    const navigation::PanoramaStageTimes& all = panorama.all_shots;
    const navigation::PanoramaStageTimes& last = panorama.after_last_shot;
    std::printf("signature: %zu features (%s), %d detected, %d duplicates in overlaps dropped\n",
                panorama.signature.size(), panorama.signature.detectors.c_str(),
                panorama.signature_stats.features_detected, panorama.signature_stats.duplicates_dropped);
    std::printf(
        "acquisition: %.2f s simulated; all stages %.0f ms CPU (projection %.0f, features %.0f, "
        "registration %.0f, signature %.0f), stitching %.0f ms; wall %.2f s\n",
        acquisition.elapsed_s(), all.total_ms(), all.projection_ms, all.features_ms, all.registration_ms,
        all.signature_ms, stitched.cpu_ms, wall_s);
    std::printf(
        "after the last shot: %.0f ms CPU (projection %.0f, features %.0f, registration %.0f, "
        "signature %.0f) + stitching %.0f ms\n",
        last.total_ms(), last.projection_ms, last.features_ms, last.registration_ms, last.signature_ms,
        stitched.cpu_ms);
    if (!output.empty()) {
      if (!cv::imwrite(output, stitched.image)) throw std::runtime_error("cannot write " + output);
      std::printf("wrote %s (%dx%d)\n", output.c_str(), stitched.image.cols, stitched.image.rows);
    }
    if (!map_file.empty()) {
      navigation::TopologicalMap map = navigation::TopologicalMap::LoadIfExists(map_file);
      for (const navigation::MapDamage& damage : map.damage()) {
        std::fprintf(stderr, "robotd-panorama: %s: %s%s\n", map_file.c_str(),
                     damage.node.empty() ? "" : ("node \"" + damage.node + "\" skipped: ").c_str(),
                     damage.reason.c_str());
      }
      if (!node_name.empty()) {
        const double now_s =
            std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
        // A fresh simulation has no odometry history: its world pose stands in for the odometry
        // of a robot that drove from node to node.
        const drivers::Pose2D odometry = rig_options.simulation.start_pose;
        map.AddNode(navigation::NodeFromPanorama(node_name, panorama, stitched.image, odometry, now_s,
                                                 rig.simulation().TrueBasePose()),
                    replace);
        if (!link_to.empty()) map.Link(node_name, link_to);
        map.Save(map_file);
        if (!map.kept_damaged_file().empty()) {
          std::printf("the damaged map was kept as %s\n", map.kept_damaged_file().string().c_str());
        }
        std::printf("map %s: %zu nodes, %zu edges (added \"%s\")\n", map_file.c_str(), map.nodes().size(),
                    map.edges().size(), node_name.c_str());
      }
      if (!map_png.empty()) {
        navigation::WriteMapPng(map, map_png);
        std::printf("wrote %s\n", map_png.c_str());
      }
    }
  });
}
