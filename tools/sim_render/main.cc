// robotd-sim-render: renders what the simulated robot's camera sees from a base pose and PTU
// angles and writes it to an image file, so a person can look at the simulated world.
//   robotd-sim-render --world config/worlds/multi_room.toml --pose 2.0 1.1 90 --pan 20 out.png
// Angles are in degrees. Exit status: 0 written, 1 bad world or pose, 2 usage error.
#include <CLI/CLI.hpp>
#include <cmath>
#include <iostream>
#include <numbers>
#include <opencv2/imgcodecs.hpp>

#include "core/config_reader.h"
#include "core/tool_main.h"
#include "drivers/sim/camera_mount.h"
#include "drivers/sim/renderer.h"
#include "drivers/sim/world_file.h"

int main(int argc, char** argv) {
  using namespace robotd::drivers;
  constexpr double kDeg = std::numbers::pi / 180.0;
  CLI::App app{"Render the simulated camera's view of a world file"};
  std::string world_file, spot, output;
  std::vector<double> pose;
  double pan_deg = 0, tilt_deg = 0;
  sim::RenderOptions render;
  app.add_option("--world", world_file, "World file (TOML, docs/worlds.md)")->required()->check(CLI::ExistingFile);
  auto* pose_option = app.add_option("--pose", pose, "Base pose X Y THETA (metres, metres, degrees)")->expected(3);
  app.add_option("--spot", spot, "Use the pose of a named spot of the world instead of --pose")->excludes(pose_option);
  app.add_option("--pan", pan_deg, "PTU pan in degrees, positive to the left");
  app.add_option("--tilt", tilt_deg, "PTU tilt in degrees, positive up");
  app.add_option("--width", render.width_px, "Image width in pixels")->check(CLI::Range(8, 8192));
  app.add_option("--height", render.height_px, "Image height in pixels")->check(CLI::Range(8, 8192));
  app.add_option("--focal", render.focal_length_px, "Focal length in pixels")->check(CLI::Range(1.0, 1e5));
  app.add_option("output", output, "Image file to write (.png, .jpg, ...)")->required();
  CLI11_PARSE(app, argc, argv);

  return robotd::RunTool("robotd-sim-render", [&] {
    const sim::World world = sim::LoadWorld(world_file);
    Pose2D base;
    if (!spot.empty()) {
      const sim::Spot* found = world.FindSpot(spot);
      if (found == nullptr) throw std::invalid_argument(world_file + ": no spot named \"" + spot + "\"");
      base = found->pose;
    } else if (pose.size() == 3) {
      base = {pose[0], pose[1], pose[2] * kDeg};
    } else if (const sim::Spot* start = world.FindSpot(world.start_spot)) {
      base = start->pose;
    }
    const sim::CameraPose camera = sim::CameraPoseFor(base, {pan_deg * kDeg, tilt_deg * kDeg}, sim::CameraMount{});
    const cv::Mat image = sim::RenderView(world, camera, render);
    if (!cv::imwrite(output, image)) throw std::runtime_error("cannot write " + output);
    std::cout << "wrote " << output << " (" << image.cols << "x" << image.rows << ") from x=" << base.x_m
              << " y=" << base.y_m << " theta=" << base.theta_rad / kDeg << " deg, pan=" << pan_deg
              << " tilt=" << tilt_deg << " deg\n";
  });
}
