// bench_render: time to render one simulated camera frame on one core (target <= 10 ms for
// 640x480, issue 4), for each shipped world and a few views, plus the camera effects.
// Prints a table: median, 95th percentile and worst of N frames, in milliseconds.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <numbers>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "drivers/sim/camera_effects.h"
#include "drivers/sim/camera_mount.h"
#include "drivers/sim/renderer.h"
#include "drivers/sim/world_file.h"

namespace {

using namespace robotd::drivers;
using Clock = std::chrono::steady_clock;
constexpr double kDeg = std::numbers::pi / 180.0;

struct Timing {
  double median_ms, p95_ms, worst_ms;  // wall clock
  double cpu_median_ms;                // this thread's CPU time (what one core spends, whatever the load)
};

double ThreadCpuMs() {
  timespec now{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &now);
  return now.tv_sec * 1e3 + now.tv_nsec / 1e6;
}

template <typename Work>
Timing Measure(int frames, Work&& work) {
  std::vector<double> ms, cpu_ms;
  for (int i = 0; i < 3; ++i) work(i);  // warm caches
  for (int i = 0; i < frames; ++i) {
    const auto start = Clock::now();
    const double cpu_start = ThreadCpuMs();
    work(i);
    cpu_ms.push_back(ThreadCpuMs() - cpu_start);
    ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - start).count());
  }
  std::sort(ms.begin(), ms.end());
  std::sort(cpu_ms.begin(), cpu_ms.end());
  return {ms[ms.size() / 2], ms[std::min(ms.size() - 1, ms.size() * 95 / 100)], ms.back(), cpu_ms[cpu_ms.size() / 2]};
}

void Row(const std::string& name, const std::string& view, const Timing& t) {
  std::printf("| %-12s | %-38s | %8.2f | %8.2f | %8.2f | %8.2f |\n", name.c_str(), view.c_str(), t.cpu_median_ms,
              t.median_ms, t.p95_ms, t.worst_ms);
}

}  // namespace

int main(int argc, char** argv) {
  cv::setNumThreads(1);
  const int frames = argc > 1 ? std::max(5, std::atoi(argv[1])) : 60;
  const std::filesystem::path worlds = std::filesystem::path(ROBOTD_SOURCE_DIR) / "config" / "worlds";
  std::printf("bench_render: %d frames per row, one thread (cv::setNumThreads(1)), times in ms;\n"
              "cpu = CPU time of the rendering thread (independent of machine load), wall = elapsed\n\n", frames);
  std::printf("| %-12s | %-38s | %8s | %8s | %8s | %8s |\n", "world", "view", "cpu med", "wall med", "wall p95",
              "wall max");
  std::printf("|%s|%s|%s|%s|%s|%s|\n", std::string(14, '-').c_str(), std::string(40, '-').c_str(),
              std::string(10, '-').c_str(), std::string(10, '-').c_str(), std::string(10, '-').c_str(),
              std::string(10, '-').c_str());

  const sim::CameraMount mount;
  for (const char* file : {"square_room.toml", "lab.toml", "corridor.toml", "multi_room.toml"}) {
    const std::filesystem::path path = worlds / file;
    if (!std::filesystem::exists(path)) continue;
    const sim::World world = sim::LoadWorld(path);
    const Pose2D start = world.FindSpot(world.start_spot) ? world.FindSpot(world.start_spot)->pose : Pose2D{};
    const std::string name = std::filesystem::path(file).stem().string();
    sim::RenderOptions options;
    // A full pan sweep: every frame a different direction, level.
    Row(name, "640x480 bilinear, pan sweep", Measure(frames, [&](int i) {
          const PanTiltPose ptu{(i * 37 % 360 - 180) * kDeg, 0};
          cv::Mat image = sim::RenderView(world, sim::CameraPoseFor(start, ptu, mount), options);
        }));
    Row(name, "640x480 bilinear, pan sweep, tilt -30", Measure(frames, [&](int i) {
          const PanTiltPose ptu{(i * 37 % 360 - 180) * kDeg, -30 * kDeg};
          cv::Mat image = sim::RenderView(world, sim::CameraPoseFor(start, ptu, mount), options);
        }));
    sim::RenderOptions nearest = options;
    nearest.bilinear = false;
    Row(name, "640x480 nearest texel, pan sweep", Measure(frames, [&](int i) {
          const PanTiltPose ptu{(i * 37 % 360 - 180) * kDeg, 0};
          cv::Mat image = sim::RenderView(world, sim::CameraPoseFor(start, ptu, mount), nearest);
        }));
  }

  // Camera effects on a rendered frame (they run after the render when enabled).
  const sim::World room = sim::LoadWorld(worlds / "square_room.toml");
  const cv::Mat frame = sim::RenderView(room, sim::CameraPoseFor(room.FindSpot("center")->pose, {}, mount), {});
  sim::CameraEffects effects({}, 1);
  Row("effects", "sensor noise sigma 2", Measure(frames, [&](int) {
        cv::Mat image = frame.clone();
        effects.AddNoise(image, 2.0);
      }));
  Row("effects", "motion blur 12 px (pan at 20 deg/s)", Measure(frames, [&](int) {
        cv::Mat image = frame.clone();
        sim::ApplyMotionBlur(image, {12.0, 0.0});
      }));
  Row("effects", "motion blur 8 px diagonal", Measure(frames, [&](int) {
        cv::Mat image = frame.clone();
        sim::ApplyMotionBlur(image, {6.0, 5.3});
      }));
  return 0;
}
