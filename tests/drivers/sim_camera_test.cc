// The simulated camera through the Camera interface: frames at the camera rate with timestamps
// and the PTU pose at exposure, exposure/gain/lighting change brightness, motion blur while the
// PTU moves, and time scaling of the shared clock.
#include "drivers/sim/sim_camera.h"

#include <gtest/gtest.h>

#include <chrono>
#include <numbers>
#include <opencv2/imgproc.hpp>
#include <thread>

#include "drivers/sim/sim_base.h"
#include "drivers/sim/sim_heading.h"
#include "drivers/sim/sim_pan_tilt.h"
#include "drivers/sim/world_file.h"
#include "support/angles.h"
#include "support/stepping_clock.h"
#include "tests/drivers/support/sim_test_support.h"

namespace robotd::drivers::sim {
namespace sim_camera_test {
using ::robotd::test_support::kDeg;

std::shared_ptr<const World> SquareRoom() {
  static const std::shared_ptr<const World> world = std::make_shared<const World>(
      LoadWorld(std::filesystem::path(ROBOTD_SOURCE_DIR) / "config" / "worlds" / "square_room.toml"));
  return world;
}

std::shared_ptr<Simulation> MakeSim(std::shared_ptr<Clock> clock) {
  SimulationOptions options;
  options.start_pose = SquareRoom()->FindSpot("center")->pose;
  return std::make_shared<Simulation>(SquareRoom(), std::move(clock), options);
}

SimCameraOptions Small() {
  SimCameraOptions options;
  options.render.width_px = 320;
  options.render.height_px = 240;
  options.render.focal_length_px = 386;
  options.noise_sigma_dn = 0;
  return options;
}

double Sharpness(const cv::Mat& image) {
  cv::Mat grey, laplacian;
  cv::cvtColor(image, grey, cv::COLOR_BGR2GRAY);
  cv::Laplacian(grey, laplacian, CV_64F);
  cv::Scalar mean, stddev;
  cv::meanStdDev(laplacian, mean, stddev);
  return stddev[0] * stddev[0];
}

TEST(SimCamera, FramesComeAtTheCameraRateWithTimestampsAndPtuPose) {
  auto clock = std::make_shared<::robotd::test_support::SteppingClock>();
  auto sim = MakeSim(clock);
  SimPanTilt ptu(sim);
  ptu.Open();
  SimCameraOptions options = Small();
  options.rate_hz = 20;
  SimCamera camera(sim, options, true);
  EXPECT_THROW(camera.Grab(Seconds(1)), DriverError);
  camera.Open();
  EXPECT_EQ(camera.Info().width_px, 320);
  EXPECT_DOUBLE_EQ(camera.Info().focal_length_px, 386);
  ptu.MoveTo({30 * kDeg, -10 * kDeg});
  std::optional<Frame> previous;
  for (int i = 0; i < 5; ++i) {
    std::optional<Frame> frame = camera.Grab(Seconds(1));
    ASSERT_TRUE(frame.has_value());
    EXPECT_EQ(frame->image.size(), cv::Size(320, 240));
    EXPECT_EQ(frame->image.type(), CV_8UC3);
    ASSERT_TRUE(frame->ptu_at_exposure.has_value());
    EXPECT_NEAR(frame->timestamp.count(), clock->Now().count(), 1e-9);
    if (previous) {
      EXPECT_EQ(frame->sequence, previous->sequence + 1);
      EXPECT_NEAR((frame->timestamp - previous->timestamp).count(), 0.05, 1e-9);
      EXPECT_GT(frame->ptu_at_exposure->pan_rad, previous->ptu_at_exposure->pan_rad);  // still panning
    }
    previous = std::move(frame);
  }
  // Nothing due within the timeout: nullopt after waiting it out. Frames missed while nobody
  // grabbed are dropped, not queued.
  EXPECT_FALSE(camera.Grab(Seconds(0.01)).has_value());
  clock->Advance(1.0);
  const std::optional<Frame> late = camera.Grab(Seconds(1));
  ASSERT_TRUE(late.has_value());
  EXPECT_GE(late->sequence, previous->sequence + 20);
  EXPECT_NEAR(late->ptu_at_exposure->pan_rad, 30 * kDeg, ptu.Limits().pan_resolution_rad);
}

TEST(SimCamera, ExposureGainAndLightingChangeBrightness) {
  auto sim = MakeSim(std::make_shared<::robotd::test_support::SteppingClock>());
  SimCamera camera(sim, Small(), false);
  camera.Open();
  auto brightness = [&] { return cv::mean(camera.Grab(Seconds(1))->image)[1]; };
  const double normal = brightness();
  camera.SetExposure(kReferenceExposureS / 2);
  EXPECT_NEAR(brightness(), normal / 2, normal * 0.05);
  camera.SetGain(6.0206);  // x2 makes up for half the exposure
  EXPECT_NEAR(brightness(), normal, normal * 0.05);
  camera.SetExposure(kReferenceExposureS);
  camera.SetGain(0);
  Lighting dusk = sim->world().lighting;
  dusk.ambient *= 0.5;
  dusk.key *= 0.5;
  sim->SetLighting(dusk);
  EXPECT_NEAR(brightness(), normal / 2, normal * 0.05);
}

TEST(SimCamera, PanningBlursUntilThePtuHasSettled) {
  // The same pan twice, with and without motion blur: frames while moving differ, settled ones not.
  auto run = [](bool blur) {
    auto clock = std::make_shared<::robotd::test_support::SteppingClock>();
    auto sim = MakeSim(clock);
    SimPanTilt ptu(sim);
    ptu.Open();
    SimCameraOptions options = Small();
    options.exposure_s = 1.0 / 30;
    options.motion_blur = blur;
    SimCamera camera(sim, options, true);
    camera.Open();
    ptu.MoveTo({-60 * kDeg, 0});
    clock->Advance(0.6);  // cruising at about 51 deg/s
    const cv::Mat moving = camera.Grab(Seconds(1))->image;
    EXPECT_TRUE(ptu.AwaitCompletion(Seconds(5)));
    const cv::Mat settled = camera.Grab(Seconds(1))->image;
    return std::pair{moving, settled};
  };
  const auto [moving_blurred, settled_blurred] = run(true);
  const auto [moving_sharp, settled_sharp] = run(false);
  EXPECT_LT(Sharpness(moving_blurred), 0.5 * Sharpness(moving_sharp));
  EXPECT_GT(Sharpness(settled_blurred), 0.95 * Sharpness(settled_sharp));
}

TEST(SimCamera, NoiseIsAddedAndRepeatsWithTheSeed) {
  auto grab = [](double sigma, uint64_t seed) {
    auto sim = MakeSim(std::make_shared<::robotd::test_support::SteppingClock>());
    SimCameraOptions options = Small();
    options.noise_sigma_dn = sigma;
    options.seed = seed;
    SimCamera camera(sim, options, false);
    camera.Open();
    cv::Mat image;
    camera.Grab(Seconds(1))->image.convertTo(image, CV_32F);
    return image;
  };
  const cv::Mat clean = grab(0, 1), noisy = grab(3, 1), again = grab(3, 1), other = grab(3, 2);
  cv::Scalar mean, stddev;
  cv::meanStdDev(noisy - clean, mean, stddev);
  EXPECT_NEAR(stddev[0], 3.0, 0.6);  // a little less than 3 where pixels saturate at 0 or 255
  EXPECT_EQ(cv::norm(noisy, again, cv::NORM_INF), 0);
  EXPECT_GT(cv::norm(noisy, other, cv::NORM_INF), 0);
}

TEST(SimCamera, ScaledClockRunsSimulatedTimeFaster) {
  auto sim = MakeSim(MakeScaledClock(20));  // 20 simulated seconds per real second
  SimCameraOptions options = Small();
  options.rate_hz = 10;
  SimCamera camera(sim, options, false);
  camera.Open();
  const auto start = std::chrono::steady_clock::now();
  const std::optional<Frame> first = camera.Grab(Seconds(5));
  std::optional<Frame> last;
  for (int i = 0; i < 10; ++i) last = camera.Grab(Seconds(5));
  const double real_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  ASSERT_TRUE(first && last);
  const double simulated_s = (last->timestamp - first->timestamp).count();
  EXPECT_GE(simulated_s, 1.0 - 1e-9);  // ten frames at 10 Hz
  EXPECT_LT(real_s, simulated_s / 20 + 0.5);
}

TEST(SimCamera, DriversOfOneWorldWorkFromSeveralThreads) {
  // The daemon's camera thread grabs while the navigator drives and pans and others read state.
  auto sim = MakeSim(MakeScaledClock(20));
  SimCameraOptions options = Small();
  options.rate_hz = 30;
  SimCamera camera(sim, options, true);
  SimPanTilt ptu(sim);
  SimBase base(sim);
  SimHeading heading(sim, {});
  camera.Open();
  ptu.Open();
  base.Open();
  heading.Open();
  std::thread grabber([&] {
    uint64_t last = 0;
    for (int i = 0; i < 15; ++i) {
      const std::optional<Frame> frame = camera.Grab(Seconds(2));
      ASSERT_TRUE(frame.has_value());
      EXPECT_GT(frame->sequence, last);
      last = frame->sequence;
    }
  });
  std::thread reader([&] {
    for (int i = 0; i < 200; ++i) {
      (void)base.State();
      (void)heading.YawRad();
      (void)ptu.Position();
      (void)camera.Health();
    }
  });
  for (int i = 0; i < 5; ++i) {
    ptu.MoveTo({(i % 2 ? 20 : -20) * kDeg, 0});
    base.SetVelocity(0.1, i % 2 ? 0.2 : -0.2);
    ptu.AwaitCompletion(Seconds(0.2));
  }
  base.Stop();
  grabber.join();
  reader.join();
  EXPECT_TRUE(ptu.AwaitCompletion(Seconds(5)));
}

}  // namespace sim_camera_test
}  // namespace robotd::drivers::sim
