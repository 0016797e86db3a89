// The real PTU-46 driver (serial code, parser, init, reconnect) against the byte-level simulator
// through a real pseudo-terminal, including every fault the simulator can inject.
#include "drivers/ptu46/ptu46_pan_tilt.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <numbers>

#include "drivers/ptu46/ptu46_simulator.h"
#include "support/angles.h"
#include "support/error_of.h"
#include "support/wait_until.h"
#include "tests/drivers/support/serial_test_support.h"

namespace robotd::drivers {
namespace ptu46_pan_tilt_test {
using ::robotd::test_support::kDeg;

using fakes::UniqueLinkPath;
using ptu46::Axis;
using ptu46::Ptu46Simulator;
using ptu46::Ptu46SimulatorOptions;
using ::robotd::test_support::WaitUntil;

Ptu46SimulatorOptions FastSimulator() {
  Ptu46SimulatorOptions options;
  options.link_path = UniqueLinkPath("ptu");
  options.unit.reset_duration = Seconds(0.2);
  // Ten times the D46's 2000 pos/s^2, so that moves in tests take tenths of a second.
  options.unit.pan.acceleration = options.unit.tilt.acceleration = 20000;
  return options;
}

Ptu46Options FastDriver(const std::string& path) {
  Ptu46Options options;
  options.serial.path = path;
  options.reply_timeout = Seconds(0.5);  // a loaded 2-core CI machine can take over 0.15 s to answer
  options.reconnect_period = Seconds(0.05);
  options.keepalive_period = Seconds(0.1);
  options.await_poll_period = Seconds(0.01);
  options.reset_timeout = Seconds(3);
  options.pan_speed_rad_s = 60 * kDeg;
  options.tilt_speed_rad_s = 60 * kDeg;
  return options;
}

// Open() returns at once; the first connect attempt runs on the supervisor thread.
bool FirstAttemptDone(const Ptu46PanTilt& ptu, double seconds = 5) {
  return WaitUntil([&] { return ptu.Health().connected || ptu.Health().errors > 0; }, seconds);
}

class Ptu46PanTiltTest
    : public fakes::SerialDriverTest<Ptu46Simulator, Ptu46SimulatorOptions, Ptu46PanTilt, Ptu46Options> {
 protected:
  Ptu46PanTiltTest()
      : SerialDriverTest(FastDriver,
                         [](const Ptu46Options& o) { return std::make_unique<Ptu46PanTilt>(o); }) {}
  void Start(Ptu46SimulatorOptions sim_options = FastSimulator()) {
    StartSimulatorAndDriver(sim_options);
    ASSERT_TRUE(FirstAttemptDone(*ptu_));
  }
  size_t Count(const std::string& command) const {
    const auto received = sim_->ReceivedCommands();
    return static_cast<size_t>(std::count(received.begin(), received.end(), command));
  }
  std::unique_ptr<Ptu46PanTilt>& ptu_ = driver_;
};

TEST_F(Ptu46PanTiltTest, InitSequenceThenEverythingIsQueried) {
  Start();
  ASSERT_TRUE(ptu_->Health().connected) << ptu_->Health().last_error;
  const auto received = sim_->ReceivedCommands();
  ASSERT_GE(received.size(), 4u);
  EXPECT_EQ(std::vector<std::string>(received.begin(), received.begin() + 4),
            (std::vector<std::string>{"ft", "ed", "ci", "i"}));
  for (const char* query : {"pr", "tr", "pn", "px", "tn", "tx", "pl", "pu", "tl", "tu", "pa", "ta", "v"}) {
    EXPECT_EQ(Count(query), 1u) << query;
  }
  // 60 deg/s at 185.1428 arc-s per position = 1167 pos/s, set once.
  EXPECT_EQ(Count("ps1167"), 1u);
  EXPECT_EQ(Count("ts1167"), 1u);
  EXPECT_NE(ptu_->FirmwareVersion().find("Pan-Tilt Controller"), std::string::npos);
  const PanTiltLimits limits = ptu_->Limits();
  EXPECT_NEAR(limits.pan_max_rad, 3090 * 185.1428 / 3600 * kDeg, 1e-9);
  EXPECT_NEAR(limits.tilt_min_rad, -907 * 185.1428 / 3600 * kDeg, 1e-9);
  EXPECT_NEAR(limits.max_pan_speed_rad_s, 2902 * 185.1428 / 3600 * kDeg, 1e-9);
}

TEST_F(Ptu46PanTiltTest, LimitsComeFromTheUnitNotFromAssumptions) {
  // Registers unlike the D46-17.5's (the -70's are unknown; docs/hardware.md, PTU-46 guesses 46.2857).
  Ptu46SimulatorOptions sim = FastSimulator();
  for (ptu46::AxisRegisters* axis : {&sim.unit.pan, &sim.unit.tilt}) {
    axis->resolution_arcsec = 46.2857;
    axis->max_speed = 725;
    axis->min_speed = 8;
    axis->speed = 250;
  }
  sim.unit.pan.min_position = -12000;
  sim.unit.pan.max_position = 12100;
  sim.unit.tilt.min_position = -3600;
  sim.unit.tilt.max_position = 2400;
  Start(sim);
  const auto info = ptu_->UnitInfo();
  ASSERT_TRUE(info.has_value());
  EXPECT_EQ(info->pan_resolution_arcsec, 46.2857);
  EXPECT_EQ(info->pan_max, 12100);
  EXPECT_EQ(info->tilt_min, -3600);
  // 60 deg/s would be 4667 pos/s: clamped to the unit's 725.
  EXPECT_EQ(info->pan_speed, 725);
  const PanTiltLimits limits = ptu_->Limits();
  EXPECT_NEAR(limits.pan_max_rad, 12100 * 46.2857 / 3600 * kDeg, 1e-9);
  EXPECT_NEAR(limits.pan_resolution_rad, 46.2857 / 3600 * kDeg, 1e-12);
}

TEST_F(Ptu46PanTiltTest, MovesInRadiansAndAwaitsCompletion) {
  Start();
  ptu_->MoveTo({30 * kDeg, -10 * kDeg});
  EXPECT_TRUE(ptu_->AwaitCompletion(Seconds(5)));
  const double resolution = 185.1428 / 3600 * kDeg;
  const PanTiltPose at = ptu_->Position();
  EXPECT_NEAR(at.pan_rad, 30 * kDeg, resolution);
  EXPECT_NEAR(at.tilt_rad, -10 * kDeg, resolution);
  EXPECT_EQ(sim_->Position(Axis::kPan), std::lround(30 * 3600 / 185.1428));
  EXPECT_EQ(sim_->Position(Axis::kTilt), std::lround(-10 * 3600 / 185.1428));
  ptu_->MoveBy({-5 * kDeg, 5 * kDeg});
  EXPECT_TRUE(ptu_->AwaitCompletion(Seconds(5)));
  EXPECT_NEAR(ptu_->Position().pan_rad, 25 * kDeg, resolution);
  EXPECT_NEAR(ptu_->Position().tilt_rad, -5 * kDeg, resolution);
}

TEST_F(Ptu46PanTiltTest, InvertedAxesFlipSignsBothWays) {
  Ptu46SimulatorOptions sim = FastSimulator();
  driver_options_ = FastDriver(sim.link_path);
  driver_options_->invert_pan = true;
  Start(sim);
  ptu_->MoveTo({10 * kDeg, 0});
  EXPECT_TRUE(ptu_->AwaitCompletion(Seconds(5)));
  EXPECT_EQ(sim_->Position(Axis::kPan), -std::lround(10 * 3600 / 185.1428));
  EXPECT_NEAR(ptu_->Position().pan_rad, 10 * kDeg, 1e-3);
  const PanTiltLimits limits = ptu_->Limits();
  EXPECT_LT(limits.pan_min_rad, limits.pan_max_rad);
}

TEST_F(Ptu46PanTiltTest, AwaitReturnsFalseWhenTheCallersTimeoutIsShort) {
  Start();
  ptu_->MoveTo({60 * kDeg, 0});
  EXPECT_FALSE(ptu_->AwaitCompletion(Seconds(0.05)));
  EXPECT_TRUE(ptu_->AwaitCompletion(Seconds(10)));
}

TEST_F(Ptu46PanTiltTest, AStuckAxisFailsTheAwaitAfterItsExpectedTime) {
  Ptu46SimulatorOptions sim = FastSimulator();
  driver_options_ = FastDriver(sim.link_path);
  driver_options_->completion_time_slack = Seconds(0.2);
  Start(sim);
  sim_->Jam(Axis::kPan, true);
  ptu_->MoveTo({20 * kDeg, 0});  // ~0.39 s at 60 deg/s with the ramps: counts as stuck after ~0.8 s
  const auto start = std::chrono::steady_clock::now();
  EXPECT_THAT(::robotd::test_support::ErrorOf<DriverError>([&] { ptu_->AwaitCompletion(Seconds(10)); }),
              ::testing::HasSubstr("did not finish"));
  const double waited = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_GT(waited, 0.5);
  EXPECT_LT(waited, 2.0);  // derived from distance and speed, not the caller's 10 s
  sim_->Jam(Axis::kPan, false);
  ptu_->MoveTo({20 * kDeg, 0});  // a new move gets a new allowance
  EXPECT_TRUE(ptu_->AwaitCompletion(Seconds(5)));
}

TEST_F(Ptu46PanTiltTest, TargetsOutsideTheLimitsAreRefusedBeforeSending) {
  Start();
  const size_t before = sim_->ReceivedCommands().size();
  EXPECT_THAT(::robotd::test_support::ErrorOf<ptu46::PanTiltLimitError>([&] {
                ptu_->MoveTo({170 * kDeg, 0});
              }),
              ::testing::HasSubstr("pan target 3306 exceeds max 3090"));
  EXPECT_THROW(ptu_->MoveTo({0, -60 * kDeg}), ptu46::PanTiltLimitError);
  EXPECT_THROW(ptu_->MoveTo({std::nan(""), 0}), ptu46::PanTiltLimitError);
  EXPECT_EQ(sim_->ReceivedCommands().size(), before);
}

TEST_F(Ptu46PanTiltTest, UnitRefusalIsTypedAndCarriesTheUnitsMessage) {
  Start();
  sim_->RefuseNext("Axis Error");
  try {
    ptu_->MoveTo({10 * kDeg, 0});
    FAIL() << "no error";
  } catch (const ptu46::Ptu46Error& error) {
    EXPECT_EQ(error.unit_message(), "Axis Error");
    EXPECT_EQ(error.command(), "pp194");
  }
  const DeviceHealth health = ptu_->Health();
  EXPECT_TRUE(health.connected);  // the unit answered: the link is fine
  EXPECT_NE(health.last_error.find("Axis Error"), std::string::npos);
  ptu_->MoveTo({10 * kDeg, 0});
  EXPECT_TRUE(ptu_->AwaitCompletion(Seconds(5)));
}

TEST_F(Ptu46PanTiltTest, HaltStopsAMoveAndAwaitEndsWhereItStopped) {
  Start();
  ptu_->MoveTo({150 * kDeg, 0});
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  ptu_->Halt();
  EXPECT_TRUE(ptu_->AwaitCompletion(Seconds(3)));
  const long stopped = sim_->Position(Axis::kPan);
  EXPECT_GT(stopped, 0);
  EXPECT_LT(stopped, 2900);
  EXPECT_GE(Count("h"), 1u);
}

TEST_F(Ptu46PanTiltTest, ResetRunsTheCalibrationAndRequeries) {
  Start();
  ptu_->MoveTo({20 * kDeg, 5 * kDeg});
  ASSERT_TRUE(ptu_->AwaitCompletion(Seconds(5)));
  const auto start = std::chrono::steady_clock::now();
  ptu_->Reset();
  EXPECT_GE(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 0.18);
  EXPECT_EQ(sim_->Position(Axis::kPan), 0);
  EXPECT_EQ(Count("r"), 1u);
  EXPECT_EQ(Count("pr"), 2u);  // limits re-read after the recalibration
  EXPECT_NEAR(ptu_->Position().pan_rad, 0, 1e-9);
}

TEST_F(Ptu46PanTiltTest, UncalibratedUnitIsResetAtOpen) {
  Ptu46SimulatorOptions sim = FastSimulator();
  sim.unit.calibrated = false;
  Start(sim);
  ASSERT_TRUE(ptu_->Health().connected) << ptu_->Health().last_error;
  EXPECT_EQ(Count("r"), 1u);
  EXPECT_GT(ptu_->Limits().pan_max_rad, 2.7);
}

TEST_F(Ptu46PanTiltTest, UncalibratedUnitWithoutResetPermissionIsReported) {
  Ptu46SimulatorOptions sim = FastSimulator();
  sim.unit.calibrated = false;
  driver_options_ = FastDriver(sim.link_path);
  driver_options_->reset_if_uncalibrated = false;
  Start(sim);
  const DeviceHealth health = ptu_->Health();
  EXPECT_FALSE(health.connected);
  EXPECT_NE(health.last_error.find("not calibrated"), std::string::npos) << health.last_error;
  EXPECT_EQ(Count("r"), 0u);
  EXPECT_THROW(ptu_->MoveTo({0, 0}), DriverError);
}

TEST_F(Ptu46PanTiltTest, GarbageBytesOnTheLineAreSkipped) {
  Start();
  for (int i = 0; i < 5; ++i) {
    sim_->InjectGarbage(40);
    EXPECT_NO_THROW(ptu_->Position());
  }
  EXPECT_TRUE(ptu_->Health().connected);
}

TEST_F(Ptu46PanTiltTest, ADroppedReplyIsRetriedAndCounted) {
  Start();
  const uint64_t errors_before = ptu_->Health().errors;
  sim_->DropReplies(1);
  ptu_->MoveTo({5 * kDeg, 0});
  EXPECT_TRUE(ptu_->AwaitCompletion(Seconds(5)));
  const DeviceHealth health = ptu_->Health();
  EXPECT_TRUE(health.connected);
  EXPECT_GT(health.errors, errors_before);
  EXPECT_NE(health.last_error.find("no reply"), std::string::npos) << health.last_error;
}

TEST_F(Ptu46PanTiltTest, SilentUnitIsReportedAndReconnectedWhenItSpeaksAgain) {
  Start();
  sim_->SetSilent(true);
  EXPECT_THROW(ptu_->Position(), DriverError);
  DeviceHealth health = ptu_->Health();
  EXPECT_FALSE(health.connected);
  EXPECT_NE(health.last_error.find("no reply"), std::string::npos) << health.last_error;
  EXPECT_THROW(ptu_->MoveTo({0, 0}), DriverError);
  sim_->SetSilent(false);
  ASSERT_TRUE(WaitUntil([&] { return ptu_->Health().connected; }, 5));
  health = ptu_->Health();
  EXPECT_EQ(health.reconnects, 1u);
  EXPECT_TRUE(health.last_error.empty());
  EXPECT_GE(Count("ft"), 2u);  // re-initialised
  EXPECT_GE(Count("pr"), 2u);  // and re-queried
  EXPECT_NO_THROW(ptu_->Position());
}

TEST_F(Ptu46PanTiltTest, VanishedPortIsNoticedWhileIdleAndReconnected) {
  Start();
  sim_->Unplug();
  // No command from us: the keep-alive query notices.
  ASSERT_TRUE(WaitUntil([&] { return !ptu_->Health().connected; }, 3));
  EXPECT_THROW(ptu_->Position(), DriverError);
  std::this_thread::sleep_for(std::chrono::milliseconds(150));  // a few failed reopen attempts
  EXPECT_FALSE(ptu_->Health().connected);
  sim_->Plug();
  ASSERT_TRUE(WaitUntil([&] { return ptu_->Health().connected; }, 5)) << ptu_->Health().last_error;
  EXPECT_EQ(ptu_->Health().reconnects, 1u);
  ptu_->MoveTo({-10 * kDeg, 0});
  EXPECT_TRUE(ptu_->AwaitCompletion(Seconds(5)));
}

TEST_F(Ptu46PanTiltTest, UnitAbsentAtOpenIsReportedThenPickedUp) {
  const std::string path = UniqueLinkPath("ptu_late");
  ptu_ = std::make_unique<Ptu46PanTilt>(FastDriver(path));
  EXPECT_NO_THROW(ptu_->Open());
  ASSERT_TRUE(FirstAttemptDone(*ptu_));
  EXPECT_FALSE(ptu_->Health().connected);
  EXPECT_NE(ptu_->Health().last_error.find(path), std::string::npos) << ptu_->Health().last_error;
  EXPECT_THROW(ptu_->Position(), DriverError);
  Ptu46SimulatorOptions sim = FastSimulator();
  sim.link_path = path;
  sim_ = std::make_unique<Ptu46Simulator>(sim, MakeSteadyClock());
  ASSERT_TRUE(WaitUntil([&] { return ptu_->Health().connected; }, 5)) << ptu_->Health().last_error;
  EXPECT_EQ(ptu_->Health().reconnects, 0u);  // a first connect, not a reconnect
}

TEST_F(Ptu46PanTiltTest, UnsolicitedLimitHitFailsTheMoveUntilReset) {
  Start();
  ptu_->MoveTo({100 * kDeg, 0});
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  sim_->EmitLimitHit(Axis::kPan);
  EXPECT_THAT(test_support::ErrorOf<DriverError>([&] { ptu_->AwaitCompletion(Seconds(5)); }),
              ::testing::HasSubstr("\"!P\""));
  EXPECT_NE(ptu_->Health().last_error.find("needs a reset"), std::string::npos);
  EXPECT_TRUE(ptu_->Health().connected);
  ptu_->Reset();
  ptu_->MoveTo({10 * kDeg, 0});
  EXPECT_TRUE(ptu_->AwaitCompletion(Seconds(5)));
}

class Ptu46LineEndTest : public Ptu46PanTiltTest, public ::testing::WithParamInterface<std::string> {};

TEST_P(Ptu46LineEndTest, WorksWithEachLineEnd) {
  Ptu46SimulatorOptions sim = FastSimulator();
  sim.line_end = GetParam();
  Start(sim);
  ASSERT_TRUE(ptu_->Health().connected) << ptu_->Health().last_error;
  ptu_->MoveTo({-20 * kDeg, 10 * kDeg});
  EXPECT_TRUE(ptu_->AwaitCompletion(Seconds(5)));
  ptu_->Reset();
  EXPECT_NEAR(ptu_->Position().tilt_rad, 0, 1e-9);
}

INSTANTIATE_TEST_SUITE_P(LineEnds, Ptu46LineEndTest, ::testing::Values("\r", "\n", "\r\n"));

TEST_F(Ptu46PanTiltTest, ConcurrentCallersAndStatusReaders) {
  // Three threads share the link: on a loaded machine (or under TSan) a reply can take longer
  // than FastDriver's 0.15 s, which is not what this test is about.
  Ptu46SimulatorOptions sim = FastSimulator();
  driver_options_ = FastDriver(sim.link_path);
  driver_options_->reply_timeout = Seconds(1);
  Start(sim);
  std::atomic<bool> stop{false};
  std::thread status([&] {
    while (!stop) {
      (void)ptu_->Health();
      (void)ptu_->Limits();
    }
  });
  std::thread reader([&] {
    for (int i = 0; i < 20; ++i) (void)ptu_->Position();
  });
  // A DriverError from the move fails the test instead of destroying running threads.
  const std::string error = test_support::ErrorOf<DriverError>([&] {
    ptu_->MoveTo({15 * kDeg, 0});
    EXPECT_TRUE(ptu_->AwaitCompletion(Seconds(5)));
  });
  reader.join();
  stop = true;
  status.join();
  EXPECT_EQ(error, "(no error)");
}

TEST_F(Ptu46PanTiltTest, OpenOnASilentUnitReturnsAtOnceAndCloseInterruptsTheAttempt) {
  sim_ = std::make_unique<Ptu46Simulator>(FastSimulator(), MakeSteadyClock());
  sim_->SetSilent(true);
  Ptu46Options options = FastDriver(sim_->Path());
  options.reply_timeout = Seconds(1);  // one silent attempt: 2 s (a reply and its retry)
  ptu_ = std::make_unique<Ptu46PanTilt>(options);
  const auto start = std::chrono::steady_clock::now();
  ptu_->Open();
  EXPECT_LT(test_support::SecondsSince(start), 0.2);  // a thread start; the attempt itself takes seconds
  EXPECT_FALSE(ptu_->Health().connected);
  std::this_thread::sleep_for(std::chrono::milliseconds(200));  // inside the first attempt
  EXPECT_LT(test_support::SecondsToRun([&] { ptu_.reset(); }), 0.3);
}

TEST_F(Ptu46PanTiltTest, CloseInterruptsAResetAtConnect) {
  Ptu46SimulatorOptions sim = FastSimulator();
  sim.unit.calibrated = false;
  sim.unit.reset_duration = Seconds(3);
  driver_options_ = FastDriver(sim.link_path);
  driver_options_->reset_timeout = Seconds(10);
  sim_ = std::make_unique<Ptu46Simulator>(sim, MakeSteadyClock());
  ptu_ = std::make_unique<Ptu46PanTilt>(*driver_options_);
  const auto start = std::chrono::steady_clock::now();
  ptu_->Open();
  EXPECT_LT(test_support::SecondsSince(start), 0.2);  // a thread start; the attempt itself takes seconds
  ASSERT_TRUE(WaitUntil([&] { return Count("r") == 1; }, 2));
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  EXPECT_LT(test_support::SecondsToRun([&] { ptu_.reset(); }), 0.3);
}

TEST(Ptu46Options, ConfigKeysMapToOptions) {
  auto doc = ConfigDocument::Parse(R"([ptu]
port = "/dev/ttyUSB1"
reply_timeout_s = 0.5
pan_speed_deg_s = 40
acceleration_deg_s2 = 80
invert_pan = true
reset_timeout_s = 45
connect_timeout_s = 2
)",
                                   "hw.toml");
  ConfigSection section = doc.Root().Section("ptu");
  const Ptu46Options options = ReadPtu46Options(section);
  EXPECT_EQ(options.serial.path, "/dev/ttyUSB1");
  EXPECT_EQ(options.serial.baud, 9600);
  EXPECT_DOUBLE_EQ(options.reply_timeout.count(), 0.5);
  EXPECT_NEAR(options.pan_speed_rad_s, 40 * kDeg, 1e-12);
  EXPECT_NEAR(options.acceleration_rad_s2, 80 * kDeg, 1e-12);
  EXPECT_TRUE(options.invert_pan);
  EXPECT_DOUBLE_EQ(options.reset_timeout.count(), 45);
  EXPECT_DOUBLE_EQ(options.connect_timeout.count(), 2);
  EXPECT_NO_THROW(doc.RejectUnknownKeys());
  auto bad = ConfigDocument::Parse("[ptu]\nport = \"/dev/x\"\nreply_timeout_s = -1\n", "hw.toml");
  EXPECT_THAT(
      ::robotd::test_support::ErrorOf<ConfigError>([&] { ReadPtu46Options(bad.Root().Section("ptu")); }),
      ::testing::AllOf(::testing::HasSubstr("hw.toml:3"), ::testing::HasSubstr("ptu.reply_timeout_s")));
  auto short_connect = ConfigDocument::Parse(
      "[ptu]\nport = \"/dev/x\"\nreply_timeout_s = 2\nconnect_timeout_s = 1\n", "hw.toml");
  EXPECT_THAT(::robotd::test_support::ErrorOf<ConfigError>(
                  [&] { ReadPtu46Options(short_connect.Root().Section("ptu")); }),
              ::testing::HasSubstr("Ptu46Options.connect_timeout: must be at least reply_timeout"));
}

}  // namespace ptu46_pan_tilt_test
}  // namespace robotd::drivers
