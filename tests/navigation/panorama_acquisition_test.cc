// Panorama acquisition against the simulated PTU and camera: one shot per planned pan, each
// exposed after the unit settled and carrying the pose it reports, short steps, and clear errors
// when the unit or the camera fails mid-sweep.
#include "navigation/panorama_acquisition.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <filesystem>

#include "support/error_of.h"
#include "tools/panorama/sim_rig.h"

namespace robotd::navigation {
namespace panorama_acquisition_test {

constexpr double kDeg = M_PI / 180;

std::shared_ptr<const drivers::sim::World> SquareRoom() {
  static const auto world = std::make_shared<const drivers::sim::World>(drivers::sim::LoadWorld(
      std::filesystem::path(ROBOTD_SOURCE_DIR) / "config" / "worlds" / "square_room.toml"));
  return world;
}

tools::panorama::SimRigOptions RigOptions() {
  tools::panorama::SimRigOptions options;
  options.simulation.start_pose = tools::panorama::SpotPose(*SquareRoom(), "center");
  return options;
}

// A unit that fails its `fail_on`-th move (counting from 1) like a PTU-46 that reports an error.
class FaultyPanTilt final : public drivers::PanTilt {
 public:
  FaultyPanTilt(drivers::PanTilt& real, int fail_on) : PanTilt("faulty"), real_(real), fail_on_(fail_on) {}
  void Open() override {}
  void Close() override {}
  drivers::PanTiltLimits Limits() const override { return real_.Limits(); }
  void MoveTo(drivers::PanTiltPose target) override {
    if (++moves_ == fail_on_)
      throw drivers::DriverError("ptu46", "pan axis position error (the unit answered !P)");
    real_.MoveTo(target);
  }
  bool AwaitCompletion(Seconds timeout) override { return real_.AwaitCompletion(timeout); }
  drivers::PanTiltPose Position() override { return real_.Position(); }
  void Halt() override {
    ++halts_;
    real_.Halt();
  }
  drivers::DeviceHealth Health() const override { return real_.Health(); }
  int halts() const { return halts_; }

 private:
  drivers::PanTilt& real_;
  int fail_on_;
  int moves_ = 0;
  int halts_ = 0;
};

// A camera that never delivers (unplugged mid-sweep): waits out every timeout.
class SilentFrames final : public FrameSource {
 public:
  explicit SilentFrames(const Clock& clock) : clock_(clock) {}
  std::optional<drivers::Frame> FrameExposedAfter(Seconds, Seconds timeout) override {
    clock_.SleepFor(timeout);
    return std::nullopt;
  }

 private:
  const Clock& clock_;
};

TEST(PanoramaAcquisition, TakesOneSettledShotPerPlannedPanInShortSteps) {
  tools::panorama::SimRig rig(SquareRoom(), RigOptions());
  PanoramaAcquisitionOptions options;
  PanoramaAcquisition acquisition(rig.pan_tilt(), rig.frames(), rig.clock(), 772.5, 640, options);
  ASSERT_EQ(acquisition.shot_count(), 12);
  EXPECT_TRUE(acquisition.plan().closes_circle);
  int steps = 0, new_shots = 0;
  double longest_step_s = 0;
  while (!acquisition.Done()) {
    const Seconds before = rig.clock().Now();
    acquisition.Step();
    longest_step_s = std::max(longest_step_s, (rig.clock().Now() - before).count());
    if (acquisition.TakeNewShot()) ++new_shots;
    ASSERT_LT(++steps, 1000);
  }
  EXPECT_FALSE(acquisition.Step());
  EXPECT_EQ(new_shots, 12);
  // Cancellation between steps is effective within 0.3 s (a slice plus at most one frame period).
  EXPECT_LE(longest_step_s, options.slice_s + 1.0 / 30 + 1e-6);
  const double step_rad = 185.1428 / 3600 * kDeg;
  const std::vector<PanoramaShot>& shots = acquisition.shots();
  ASSERT_EQ(shots.size(), 12u);
  for (size_t i = 0; i < shots.size(); ++i) {
    EXPECT_NEAR(shots[i].ptu.pan_rad, acquisition.plan().pan_rad[i], step_rad) << "shot " << i;
    EXPECT_NEAR(shots[i].ptu.tilt_rad, 0, step_rad);
    EXPECT_EQ(shots[i].image.size(), cv::Size(640, 480));
    if (i > 0) {
      // The unit cannot have moved 28.9 deg, rung down and settled in less than 0.3 s.
      EXPECT_GT((shots[i].timestamp - shots[i - 1].timestamp).count(), 0.3 + options.settle_time_s);
    }
  }
  // 11 moves of 28.9 deg (about 1.06 s each at 51.4 deg/s and 103 deg/s^2), the first move from
  // the centre to -158.9 deg (3.6 s) and 12 x 0.3 s of ringing and settling: about 19 s.
  EXPECT_GT(acquisition.elapsed_s(), 11 * 1.0 + 3.5 + 12 * 0.3);
  EXPECT_LT(acquisition.elapsed_s(), 11 * 1.06 + 3.6 + 12 * (0.3 + 1.0 / 30) + 0.5);
  // The unit was sent back to the centre.
  ASSERT_TRUE(rig.pan_tilt().AwaitCompletion(Seconds(10)));
  EXPECT_NEAR(rig.pan_tilt().Position().pan_rad, 0, step_rad);
}

TEST(PanoramaAcquisition, APtuFaultMidSweepNamesTheShotAndTheDeviceError) {
  tools::panorama::SimRig rig(SquareRoom(), RigOptions());
  FaultyPanTilt faulty(rig.pan_tilt(), 4);
  PanoramaAcquisition acquisition(faulty, rig.frames(), rig.clock(), 772.5, 640);
  std::string message;
  int failed_shot = -1;
  try {
    while (acquisition.Step()) {
    }
  } catch (const PanoramaAcquisitionError& error) {
    message = error.what();
    failed_shot = error.shot();
  }
  EXPECT_EQ(failed_shot, 3);
  EXPECT_NE(message.find("panorama shot 4 of 12"), std::string::npos) << message;
  EXPECT_NE(message.find("ptu46: pan axis position error"), std::string::npos) << message;
  EXPECT_EQ(acquisition.shots_taken(), 3);
  EXPECT_TRUE(acquisition.Done());
  EXPECT_FALSE(acquisition.Step());
  EXPECT_EQ(faulty.halts(), 1);
}

TEST(PanoramaAcquisition, ACameraThatStopsDeliveringFailsTheShotAfterTheFrameTimeout) {
  tools::panorama::SimRig rig(SquareRoom(), RigOptions());
  SilentFrames silent(rig.clock());
  PanoramaAcquisition acquisition(rig.pan_tilt(), silent, rig.clock(), 772.5, 640);
  const auto start = std::chrono::steady_clock::now();
  try {
    while (acquisition.Step()) {
    }
    FAIL() << "no error";
  } catch (const PanoramaAcquisitionError& error) {
    EXPECT_EQ(error.shot(), 0);
    EXPECT_NE(std::string(error.what()).find("no camera frame within 1 s"), std::string::npos)
        << error.what();
  }
  // The rig's clock runs as fast as the CPU allows; the wait for a frame also lasts the timeout
  // in real time (a camera renders in real time).
  EXPECT_GE(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 1.0);
}

TEST(PanoramaAcquisition, OptionsAreChecked) {
  tools::panorama::SimRig rig(SquareRoom(), RigOptions());
  PanoramaAcquisitionOptions options;
  options.slice_s = 0.5;  // would make cancellation slower than 0.3 s
  EXPECT_THAT(test_support::ErrorOf<std::invalid_argument>([&] {
                PanoramaAcquisition acquisition(rig.pan_tilt(), rig.frames(), rig.clock(), 772.5, 640,
                                                options);
              }),
              ::testing::HasSubstr("PanoramaAcquisitionOptions.slice_s"));
}

}  // namespace panorama_acquisition_test
}  // namespace robotd::navigation
