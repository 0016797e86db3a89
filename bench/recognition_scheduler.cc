// bench_recognition_scheduler: the daemon's recognition scheduler (daemon/scheduler.h) with the
// real recognizers (daemon/recognition_worker.h) on frames of the simulated world, for the
// policies sift, vt and both in one run (issue 15 "Speed"). Frames are rendered once (the spots
// of the world, the PTU panning across each) and fed to the scheduler's mailbox at the camera
// rate, exposed "now", as the camera feed does; the models are the ones the daemon builds from
// the world's posters (cached in --data-dir). Prints per policy: processed fps, deadline misses,
// downscaled and dropped frames, p50/p99 latency (exposure to result) at mid-run and at the end,
// process CPU per processed frame, RSS at start and end. Wall times depend on the machine's load
// (printed); CPU per frame does not.
//
//   bench_recognition_scheduler [--seconds 20] [--workers 0] [--policies sift,vt,both]
//                               [--world config/worlds/multi_room.toml] [--data-dir DIR]
#include <sys/resource.h>
#include <time.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <numbers>
#include <opencv2/core.hpp>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "core/logging.h"
#include "daemon/recognition_models.h"
#include "daemon/recognition_worker.h"
#include "daemon/scheduler.h"
#include "daemon/world_models.h"
#include "drivers/pattern/pattern_camera.h"
#include "drivers/sim/camera_mount.h"
#include "drivers/sim/renderer.h"
#include "drivers/sim/world_file.h"

namespace {

using namespace robotd;

double ResidentMb() {
  std::ifstream status("/proc/self/status");
  for (std::string line; std::getline(status, line);) {
    if (line.rfind("VmRSS:", 0) == 0) return std::atof(line.c_str() + 6) / 1024.0;
  }
  return 0;
}

double ProcessCpuMs() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return (usage.ru_utime.tv_sec + usage.ru_stime.tv_sec) * 1e3 +
         (usage.ru_utime.tv_usec + usage.ru_stime.tv_usec) / 1e3;
}

std::string LoadAverage() {
  std::ifstream file("/proc/loadavg");
  std::string one, five;
  file >> one >> five;
  return one + " " + five;
}

// The spots of the world, the PTU panning -60..60 degrees at tilt 0 from each.
std::vector<cv::Mat> RenderFrames(const drivers::sim::World& world) {
  drivers::sim::RenderOptions render;
  std::vector<cv::Mat> frames;
  for (const drivers::sim::Spot& spot : world.spots) {
    for (int pan_deg = -60; pan_deg <= 60; pan_deg += 20) {
      const drivers::PanTiltPose ptu{pan_deg * std::numbers::pi / 180, 0};
      frames.push_back(drivers::sim::RenderView(
          world, drivers::sim::CameraPoseFor(spot.pose, ptu, drivers::sim::CameraMount{}), render));
    }
  }
  return frames;
}

double ThreadCpuMs() {
  timespec now{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &now);
  return now.tv_sec * 1e3 + now.tv_nsec / 1e6;
}

// One worker on this thread, every frame at full size: CPU per frame (load-independent), p50 of
// `frames` frames, and the p50 of the stages that take at least 0.5 ms.
void PrintCpuPerFrame(const std::string& policy, std::shared_ptr<const RecognitionModels> models,
                      const std::vector<cv::Mat>& images, int frames) {
  RecognitionWorker worker([models] { return models; });
  std::vector<double> cpu;
  std::map<std::string, std::vector<double>> stages;
  for (int i = 0; i < frames; ++i) {
    drivers::Frame frame;
    frame.image = images[static_cast<size_t>(i * 7) % images.size()];
    frame.sequence = static_cast<uint64_t>(i + 1);
    const double start = ThreadCpuMs();
    const FrameWorkResult result = worker.Process(frame, WorkPlan{policy, 1.0});
    cpu.push_back(ThreadCpuMs() - start);
    for (const perception::StageTime& stage : result.stages)
      stages[stage.stage].push_back(stage.milliseconds);
  }
  auto median = [](std::vector<double> v) {
    std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
    return v[v.size() / 2];
  };
  std::string detail;
  for (auto& [stage, values] : stages) {
    const double m = median(values);
    if (m >= 0.5) detail += " " + stage + " " + std::to_string(static_cast<int>(std::lround(m)));
  }
  std::printf("| %s | %.1f |%s |\n", policy.c_str(), median(cpu), detail.c_str());
}

struct Row {
  std::string policy;
  SchedulerStats mid, end;
  double seconds = 0, cpu_ms = 0, rss_start_mb = 0, rss_end_mb = 0;
  uint64_t detections = 0;
};

Row Run(const std::string& policy, std::shared_ptr<const RecognitionModels> models,
        const std::vector<cv::Mat>& images, double seconds, int workers) {
  auto clock = MakeSteadyClock();
  drivers::PatternCameraOptions camera_options;
  camera_options.rate_hz = 30;
  drivers::PatternCamera camera(camera_options, clock);
  FrameMailbox mailbox("scheduler");
  std::atomic<uint64_t> detections{0};
  SchedulerOptions options;
  options.workers = workers;
  Scheduler scheduler(
      options, camera, mailbox, clock,
      [&](const drivers::Frame&, bool) {
        return MethodChoice{policy, ""};
      },
      [models] { return std::make_unique<RecognitionWorker>([models] { return models; }); },
      [&](const drivers::Frame&, const WorkPlan&, const FrameWorkResult& result) {
        detections += result.detections.size();
      });
  Row row;
  row.policy = policy;
  row.rss_start_mb = ResidentMb();
  const double cpu_start = ProcessCpuMs();
  scheduler.Start();
  const auto start = std::chrono::steady_clock::now();
  const auto period = std::chrono::duration<double>(1.0 / camera_options.rate_hz);
  uint64_t sequence = 0;
  bool mid_taken = false;
  for (auto next = start;
       std::chrono::steady_clock::now() - start < std::chrono::duration<double>(seconds);) {
    auto frame = std::make_shared<drivers::Frame>();
    frame->image = images[sequence % images.size()];
    frame->sequence = ++sequence;
    frame->timestamp = clock->Now();
    mailbox.Put(frame);
    if (!mid_taken &&
        std::chrono::steady_clock::now() - start >= std::chrono::duration<double>(seconds / 2)) {
      row.mid = scheduler.Stats();
      mid_taken = true;
    }
    next += std::chrono::duration_cast<std::chrono::steady_clock::duration>(period);
    std::this_thread::sleep_until(next);
  }
  row.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  scheduler.Stop();
  row.cpu_ms = ProcessCpuMs() - cpu_start;
  row.end = scheduler.Stats();
  row.rss_end_mb = ResidentMb();
  row.detections = detections.load();
  return row;
}

}  // namespace

int main(int argc, char** argv) {
  double seconds = 20;
  int workers = 0;
  std::string policies = "sift,vt,both";
  std::string world_file = std::string(ROBOTD_SOURCE_DIR) + "/config/worlds/multi_room.toml";
  std::string data_dir = "/tmp/robotd-bench-recognition";
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string flag = argv[i], value = argv[i + 1];
    if (flag == "--seconds") {
      seconds = std::atof(value.c_str());
    } else if (flag == "--workers") {
      workers = std::atoi(value.c_str());
    } else if (flag == "--policies") {
      policies = value;
    } else if (flag == "--world") {
      world_file = value;
    } else if (flag == "--data-dir") {
      data_dir = value;
    } else {
      std::fprintf(stderr, "bench_recognition_scheduler: unknown flag %s\n", flag.c_str());
      return 2;
    }
  }
  SetLogLevel(spdlog::level::warn);
  cv::setNumThreads(1);  // as the daemon
  const drivers::sim::World world = drivers::sim::LoadWorld(world_file);
  RecognitionOptions recognition;
  recognition.policy = "both";
  const auto build_start = std::chrono::steady_clock::now();
  const WorldModelBuild built = BuildMissingWorldModels(world, recognition, data_dir);
  if (!built.written.empty()) {
    std::printf("built %zu model files from %zu posters in %.1f s (cached in %s)\n", built.written.size(),
                built.objects,
                std::chrono::duration<double>(std::chrono::steady_clock::now() - build_start).count(),
                data_dir.c_str());
  }
  auto models = std::make_shared<const RecognitionModels>(LoadRecognitionModels(recognition, data_dir));
  if (!models->Supports("both")) {
    for (const std::string& error : models->errors) std::fprintf(stderr, "%s\n", error.c_str());
    return 1;
  }
  const std::vector<cv::Mat> images = RenderFrames(world);
  std::printf(
      "world %s: %zu objects, %zu frames 640x480 rendered, camera 30 Hz, %d workers, %.0f s per policy, "
      "load %s\n\n",
      world.name.c_str(), models->objects->objects().size(), images.size(),
      workers > 0 ? workers : DefaultWorkerCount(), seconds, LoadAverage().c_str());
  std::printf("CPU per full-size frame, one worker on one thread (p50 of 30 frames; stage wall ms p50):\n\n");
  std::printf("| policy | CPU ms/frame | stages (ms) |\n|---|---|---|\n");
  {
    std::stringstream list(policies);
    for (std::string policy; std::getline(list, policy, ',');) PrintCpuPerFrame(policy, models, images, 30);
  }
  std::printf("\nThe scheduler at 30 Hz:\n\n");
  std::printf(
      "| policy | processed fps | downscaled | dropped (busy/deadline) | misses | p50 ms | p99 ms mid | p99 "
      "ms end "
      "| CPU ms/frame | detections | RSS MB start -> end |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|---|\n");
  std::stringstream list(policies);
  for (std::string policy; std::getline(list, policy, ',');) {
    const Row row = Run(policy, models, images, seconds, workers);
    const SchedulerStats& s = row.end;
    std::printf(
        "| %s | %.1f | %llu | %llu (%llu/%llu) | %llu (%.1f%%) | %.1f | %.1f | %.1f | %.1f | %llu | %.0f -> "
        "%.0f |\n",
        policy.c_str(), s.frames_processed / row.seconds,
        static_cast<unsigned long long>(s.frames_downscaled),
        static_cast<unsigned long long>(s.frames_dropped), static_cast<unsigned long long>(s.dropped_busy),
        static_cast<unsigned long long>(s.dropped_deadline),
        static_cast<unsigned long long>(s.deadline_misses),
        s.frames_processed ? 100.0 * s.deadline_misses / s.frames_processed : 0.0, s.latency_ms.p50,
        row.mid.latency_ms.p99, s.latency_ms.p99, s.frames_processed ? row.cpu_ms / s.frames_processed : 0.0,
        static_cast<unsigned long long>(row.detections), row.rss_start_mb, row.rss_end_mb);
    std::fflush(stdout);
  }
  std::printf("\nload at the end %s\n", LoadAverage().c_str());
  return 0;
}
