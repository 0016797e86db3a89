// The real P2OS driver (serial code, framing, handshake, SIP parsing, keep-alive, reconnect)
// against the byte-level Pioneer simulator through a real pseudo-terminal, with faults.
#include "drivers/p2os/p2os_base.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <condition_variable>
#include <mutex>
#include <numbers>

#include "drivers/p2os/p2os_simulator.h"
#include "support/error_of.h"
#include "support/wait_until.h"
#include "tests/drivers/support/p2os_test_options.h"
#include "tests/drivers/support/serial_test_support.h"

namespace robotd::drivers {
namespace p2os_base_test {

using namespace p2os;
using fakes::UniqueLinkPath;
using ::robotd::test_support::SecondsSince;
using ::robotd::test_support::SecondsToRun;
using ::robotd::test_support::WaitUntil;
using Link = P2osRobotModel::Link;

P2osSimulatorOptions FastSimulator() {
  P2osSimulatorOptions options;
  options.link_path = UniqueLinkPath("p2os");
  options.robot.watchdog = Seconds(0.5);
  options.robot.acceleration_mm_s2 = 2000;
  options.robot.rot_acceleration_deg_s2 = 500;
  return options;
}

P2osOptions FastDriver(const std::string& path) { return fakes::FastP2osDriver(path); }

// Open() returns at once; the first connect attempt runs on the link thread.
bool FirstAttemptDone(const P2osBase& base, double seconds = 3) {
  return WaitUntil([&] { return base.Health().connected || base.Health().errors > 0; }, seconds);
}

// Every wake-up from a watchdog stop left the robot stopped or on a new setpoint, never the old one.
void ExpectNoResume(const P2osSimulator& sim) {
  for (const auto& wake : sim.WatchdogWakes()) {
    EXPECT_FALSE(wake.resumed) << "woken by command " << int(wake.command) << " at " << wake.time.count()
                               << " s with setpoint " << wake.setpoint_mm_s << " mm/s";
  }
}

// A while later the robot is still at rest with no setpoint, and was never revived.
void ExpectStaysStopped(const P2osSimulator& sim) {
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  EXPECT_EQ(sim.VelocityMmPerS(), 0);
  EXPECT_EQ(sim.SetpointMmPerS(), 0);
  ExpectNoResume(sim);
}

bool IsZeroMotion(const DecodedCommand& c) {
  return c.command == kStop || ((c.command == kVel || c.command == kRVel) && c.integer == 0);
}

class P2osBaseTest
    : public fakes::SerialDriverTest<P2osSimulator, P2osSimulatorOptions, P2osBase, P2osOptions> {
 protected:
  P2osBaseTest()
      : SerialDriverTest(FastDriver, [](const P2osOptions& o) {
          return std::make_unique<P2osBase>(o, MakeSteadyClock());
        }) {}
  void Start(P2osSimulatorOptions sim = FastSimulator()) {
    StartSimulatorAndDriver(sim);
    ASSERT_TRUE(FirstAttemptDone(*base_));
  }
  std::unique_ptr<P2osBase>& base_ = driver_;
};

TEST_F(P2osBaseTest, ZeroMotionThenHandshakeOpenAndEnable) {
  Start();
  ASSERT_TRUE(base_->Health().connected) << base_->Health().last_error;
  EXPECT_EQ(base_->Params()->subclass, "p2at8+");
  EXPECT_DOUBLE_EQ(base_->Params()->dist_conv_mm, 0.465);
  EXPECT_EQ(base_->RobotName(), "robotd-sim");
  EXPECT_EQ(sim_->LinkState(), Link::kOpen);
  EXPECT_TRUE(WaitUntil([&] { return base_->State().motors_enabled; }, 1));
  const auto packets = sim_->ReceivedPackets();
  ASSERT_GE(packets.size(), 9u);
  for (int i = 0; i < 3; ++i) EXPECT_TRUE(IsZeroMotion(packets[i].command)) << i;
  const uint8_t expected[] = {0, 1, 2, kOpen, kPulse, kEnable};
  for (int i = 0; i < 6; ++i) EXPECT_EQ(packets[3 + i].command.command, expected[i]) << i;
  EXPECT_EQ(packets[8].command.integer, 1);
}

TEST_F(P2osBaseTest, DrivesAndOdometryFollowsTheRobot) {
  Start();
  base_->SetVelocity(0.3, 0);
  std::this_thread::sleep_for(std::chrono::milliseconds(800));
  BaseState state = base_->State();
  EXPECT_NEAR(state.linear_mps, 0.3, 0.01);
  const Pose2D robot = sim_->PoseMm();
  EXPECT_GT(robot.x_m, 150);
  // SIPs come every 100 ms: the driver's pose lags the robot's by at most one period.
  EXPECT_NEAR(state.odometry.x_m, robot.x_m / 1000, 0.04);
  EXPECT_NEAR(state.odometry.y_m, 0, 0.005);
  base_->SetVelocity(0, 0.5);  // RVEL takes whole deg/s: 29 deg/s
  ASSERT_TRUE(WaitUntil(
      [&] { return std::abs(base_->State().angular_radps - 29 * std::numbers::pi / 180) < 0.02; }, 2));
  EXPECT_GT(base_->State().timestamp.count(), state.timestamp.count());
  base_->Stop();
  ASSERT_TRUE(WaitUntil(
      [&] { return sim_->VelocityMmPerS() == 0 && std::abs(base_->State().angular_radps) < 1e-3; }, 2));
  EXPECT_NEAR(base_->State().odometry.theta_rad, sim_->PoseMm().theta_rad, 0.01);
}

TEST_F(P2osBaseTest, SetpointsAreClampedToTheConfiguredLimits) {
  Start();
  base_->SetVelocity(5.0, 0);
  EXPECT_TRUE(WaitUntil([&] { return std::abs(sim_->SetpointMmPerS() - 500) < 1e-9; }, 1));
  EXPECT_THROW(base_->SetVelocity(std::nan(""), 0), DriverError);
}

TEST_F(P2osBaseTest, KeepAliveHoldsTheSetpointPastTheWatchdog) {
  Start();
  base_->SetVelocity(0.2, 0);
  std::this_thread::sleep_for(std::chrono::milliseconds(1100));  // two watchdog periods
  EXPECT_FALSE(sim_->WatchdogTripped());
  EXPECT_NEAR(sim_->VelocityMmPerS(), 200, 1);
  // Never more than keepalive_period (+ scheduling) between two client packets.
  const auto packets = sim_->ReceivedPackets();
  double longest = 0;
  for (size_t i = 10; i < packets.size(); ++i)
    longest = std::max(longest, (packets[i].time - packets[i - 1].time).count());
  EXPECT_LT(longest, 0.3);
  // When stopped, PULSE keeps the link alive.
  base_->Stop();
  std::this_thread::sleep_for(std::chrono::milliseconds(600));
  EXPECT_FALSE(sim_->WatchdogTripped());
  EXPECT_EQ(sim_->ReceivedPackets().back().command.command, kPulse);
}

TEST_F(P2osBaseTest, EmergencyStopIgnoresDeceleration) {
  Start();
  base_->SetVelocity(0.4, 0);
  ASSERT_TRUE(WaitUntil([&] { return sim_->VelocityMmPerS() > 390; }, 2));
  base_->EmergencyStop();
  ASSERT_TRUE(WaitUntil([&] { return sim_->VelocityMmPerS() == 0; }, 0.1));
}

TEST_F(P2osBaseTest, WheelVelocitiesGoOutAsVel2) {
  Start();
  base_->SetWheelVelocities(-0.2, 0.4);  // a negative left wheel: sent as 0x1B + magnitude
  ASSERT_TRUE(WaitUntil(
      [&] {
        const BaseState state = base_->State();
        return std::abs(state.linear_mps - 0.1) < 0.005 &&
               std::abs(state.angular_radps - 300 * 0.0034) < 0.02;
      },
      2));
  const auto packets = sim_->ReceivedPackets();
  const auto vel2 =
      std::find_if(packets.begin(), packets.end(), [](const auto& p) { return p.command.command == kVel2; });
  ASSERT_NE(vel2, packets.end());
  EXPECT_EQ(SplitVel2Argument(*vel2->command.integer), std::make_pair(-10, 20));
}

class P2osSubclassTest : public P2osBaseTest, public ::testing::WithParamInterface<std::string> {};

TEST_P(P2osSubclassTest, FactorsComeFromTheReportedSubclass) {
  P2osSimulatorOptions sim = FastSimulator();
  sim.robot.subclass = GetParam();
  sim.robot.sonar_count = 4;
  Start(sim);
  ASSERT_TRUE(base_->Health().connected) << base_->Health().last_error;
  EXPECT_EQ(base_->Params()->subclass, GetParam());
  base_->SetVelocity(0.5, 0);
  std::this_thread::sleep_for(std::chrono::milliseconds(600));
  base_->Stop();
  ASSERT_TRUE(WaitUntil([&] { return sim_->VelocityMmPerS() == 0; }, 2));
  std::this_thread::sleep_for(std::chrono::milliseconds(250));
  // Wrong factors would be off by 2.8x (1.32 vs 0.465 mm per tick).
  EXPECT_NEAR(base_->State().odometry.x_m, sim_->PoseMm().x_m / 1000, 0.003);
  ASSERT_EQ(base_->LastSip()->sonars.size(), 4u);
  EXPECT_NEAR(base_->LastSip()->sonars[0].range_mm, 2000, 1);
}

INSTANTIATE_TEST_SUITE_P(Pioneer2AT, P2osSubclassTest, ::testing::Values("p2at", "p2at8", "p2at8+"),
                         [](const auto& info) {
                           std::string name = info.param;
                           std::replace(name.begin(), name.end(), '+', 'p');
                           return name;
                         });

TEST_F(P2osBaseTest, ConfiguredSubclassOverridesTheRobots) {
  P2osSimulatorOptions sim = FastSimulator();
  driver_options_ = FastDriver(sim.link_path);
  driver_options_->subclass = "p2at";
  Start(sim);
  EXPECT_DOUBLE_EQ(base_->Params()->dist_conv_mm, 1.32);
}

// A client that opens the robot, enables the motors, drives at 300 mm/s and dies without CLOSE.
void CrashedClientDrives(P2osSimulator& sim) {
  auto port = OpenSerialPort({sim.Path(), 9600, SerialBackend::kAuto});
  for (uint8_t step = 0; step < 3; ++step) {
    port->Write(CommandPacket(step), Seconds(0.5));
    std::this_thread::sleep_for(std::chrono::milliseconds(30));
  }
  port->Write(CommandPacket(kOpen), Seconds(0.5));
  port->Write(CommandPacket(kEnable, 1), Seconds(0.5));
  port->Write(CommandPacket(kVel, 300), Seconds(0.5));
  ASSERT_TRUE(WaitUntil([&] { return sim.VelocityMmPerS() > 290; }, 2));
}

TEST_F(P2osBaseTest, StillOpenFromACrashedSessionIsClosedAndNeverResumes) {
  P2osSimulatorOptions sim_options = FastSimulator();
  sim_ = std::make_unique<P2osSimulator>(sim_options, MakeSteadyClock());
  CrashedClientDrives(*sim_);
  ASSERT_TRUE(WaitUntil([&] { return sim_->WatchdogTripped() && sim_->VelocityMmPerS() == 0; }, 3));
  const size_t before = sim_->ReceivedPackets().size();
  base_ = std::make_unique<P2osBase>(FastDriver(sim_->Path()), MakeSteadyClock());
  base_->Open();
  ASSERT_TRUE(FirstAttemptDone(*base_));
  ASSERT_TRUE(base_->Health().connected) << base_->Health().last_error;
  const auto packets = sim_->ReceivedPackets();
  ASSERT_GT(packets.size(), before + 3);
  // The first packet the still-open robot got was zero motion, not the PULSE-equal SYNC0.
  EXPECT_TRUE(IsZeroMotion(packets[before].command));
  EXPECT_EQ(packets[before].link_before, Link::kOpen);
  const bool closed = std::any_of(packets.begin() + static_cast<long>(before), packets.end(),
                                  [](const auto& p) { return p.command.command == kClose; });
  EXPECT_TRUE(closed);
  ExpectStaysStopped(*sim_);
}

TEST_F(P2osBaseTest, UnpluggedLinkIsReportedAndReconnectedWithZeroMotionFirst) {
  Start();
  base_->SetVelocity(0.2, 0);
  ASSERT_TRUE(WaitUntil([&] { return sim_->VelocityMmPerS() > 190; }, 2));
  sim_->Unplug();
  ASSERT_TRUE(WaitUntil([&] { return !base_->Health().connected; }, 2));
  EXPECT_THROW(base_->SetVelocity(0.1, 0), DriverError);
  ASSERT_TRUE(WaitUntil([&] { return sim_->WatchdogTripped(); }, 2));  // the robot stopped itself
  const size_t before = sim_->ReceivedPackets().size();
  sim_->Plug();
  ASSERT_TRUE(WaitUntil([&] { return base_->Health().connected; }, 5)) << base_->Health().last_error;
  EXPECT_EQ(base_->Health().reconnects, 1u);
  const auto packets = sim_->ReceivedPackets();
  ASSERT_GT(packets.size(), before);
  EXPECT_TRUE(IsZeroMotion(packets[before].command)) << int(packets[before].command.command);
  // The old setpoint is gone on both sides: the robot stays put until told otherwise.
  std::this_thread::sleep_for(std::chrono::milliseconds(400));
  EXPECT_EQ(sim_->VelocityMmPerS(), 0);
  ASSERT_FALSE(sim_->WatchdogWakes().empty());
  ExpectNoResume(*sim_);
  const double x_before = base_->State().odometry.x_m;
  base_->SetVelocity(0.2, 0);
  ASSERT_TRUE(WaitUntil([&] { return base_->State().odometry.x_m > x_before + 0.02; }, 2));
}

TEST_F(P2osBaseTest, SilentRobotIsReportedAndPickedUpAgain) {
  Start();
  sim_->SetSilent(true);
  ASSERT_TRUE(WaitUntil([&] { return !base_->Health().connected; }, 2));
  EXPECT_NE(base_->Health().last_error.find("no SIP"), std::string::npos) << base_->Health().last_error;
  sim_->SetSilent(false);
  ASSERT_TRUE(WaitUntil([&] { return base_->Health().connected; }, 5)) << base_->Health().last_error;
  EXPECT_EQ(base_->Health().reconnects, 1u);
}

TEST_F(P2osBaseTest, CorruptAndNoisyPacketsAreDroppedWithoutLosingTheLink) {
  Start();
  // One bad SIP and a burst of noise every 250 ms (SIPs every 100 ms, link timeout 400 ms).
  for (int i = 0; i < 5; ++i) {
    sim_->CorruptNext(1);
    sim_->InjectGarbage(60);
    std::this_thread::sleep_for(std::chrono::milliseconds(250));
  }
  EXPECT_TRUE(base_->Health().connected);
  EXPECT_EQ(base_->Health().reconnects, 0u);
  base_->SetVelocity(0.2, 0);
  EXPECT_TRUE(WaitUntil([&] { return base_->State().linear_mps > 0.19; }, 2));
}

TEST_F(P2osBaseTest, StallBumpersAndBatteryReachTheState) {
  P2osSimulatorOptions sim = FastSimulator();
  sim.robot.arcos_fields = true;
  Start(sim);
  sim_->SetStall(false, true);
  sim_->SetBumpers(0x03, 0x10);
  sim_->SetBattery(11.8);
  ASSERT_TRUE(WaitUntil([&] { return base_->State().stalled; }, 1));
  EXPECT_TRUE(WaitUntil([&] { return std::abs(base_->State().battery_v - 11.8) < 1e-9; }, 1));
  const auto sip = base_->LastSip();
  ASSERT_TRUE(sip.has_value());
  EXPECT_TRUE(sip->right_stall);
  EXPECT_EQ(sip->front_bumpers, 0x03);
  EXPECT_EQ(sip->rear_bumpers, 0x10);
  EXPECT_TRUE(sip->rot_vel_deg_s.has_value());
}

TEST_F(P2osBaseTest, CloseStopsTheRobotThenClosesTheServers) {
  Start();
  base_->SetVelocity(0.3, 0);
  ASSERT_TRUE(WaitUntil([&] { return sim_->VelocityMmPerS() > 290; }, 2));
  const size_t before = sim_->ReceivedPackets().size();
  base_.reset();  // the destructor closes
  ASSERT_TRUE(WaitUntil([&] { return sim_->LinkState() == Link::kWaitSync0; }, 1));
  const auto packets = sim_->ReceivedPackets();
  std::vector<DecodedCommand> tail;
  for (size_t i = before; i < packets.size(); ++i) tail.push_back(packets[i].command);
  const auto close =
      std::find_if(tail.begin(), tail.end(), [](const auto& c) { return c.command == kClose; });
  ASSERT_NE(close, tail.end());
  ASSERT_GE(close - tail.begin(), 3);
  for (auto it = close - 3; it != close; ++it) EXPECT_TRUE(IsZeroMotion(*it));
  EXPECT_EQ(sim_->VelocityMmPerS(), 0);
}

TEST_F(P2osBaseTest, RobotAbsentAtOpenIsReportedThenPickedUp) {
  const std::string path = UniqueLinkPath("p2os_late");
  base_ = std::make_unique<P2osBase>(FastDriver(path), MakeSteadyClock());
  EXPECT_NO_THROW(base_->Open());
  ASSERT_TRUE(FirstAttemptDone(*base_));
  EXPECT_FALSE(base_->Health().connected);
  EXPECT_THROW(base_->SetVelocity(0.1, 0), DriverError);
  EXPECT_NO_THROW(base_->Stop());
  P2osSimulatorOptions sim = FastSimulator();
  sim.link_path = path;
  sim_ = std::make_unique<P2osSimulator>(sim, MakeSteadyClock());
  ASSERT_TRUE(WaitUntil([&] { return base_->Health().connected; }, 5)) << base_->Health().last_error;
}

TEST_F(P2osBaseTest, ConnectingToARobotLeftMovingStopsItFirst) {
  P2osSimulatorOptions sim_options = FastSimulator();
  sim_options.robot.watchdog = Seconds(2.0);  // the P2OS default: still driving when we connect
  sim_ = std::make_unique<P2osSimulator>(sim_options, MakeSteadyClock());
  CrashedClientDrives(*sim_);
  ASSERT_FALSE(sim_->WatchdogTripped());
  const size_t before = sim_->ReceivedPackets().size();
  base_ = std::make_unique<P2osBase>(FastDriver(sim_->Path()), MakeSteadyClock());
  base_->Open();
  // 300 mm/s at 2000 mm/s^2 takes 0.15 s to stop.
  ASSERT_TRUE(WaitUntil([&] { return sim_->VelocityMmPerS() == 0; }, 1));
  ASSERT_TRUE(FirstAttemptDone(*base_));
  ASSERT_TRUE(base_->Health().connected) << base_->Health().last_error;
  const auto packets = sim_->ReceivedPackets();
  ASSERT_GT(packets.size(), before + 3);
  for (size_t i = before; i < before + 3; ++i) EXPECT_TRUE(IsZeroMotion(packets[i].command)) << i;
  EXPECT_EQ(packets[before].command.command, kStop);
  EXPECT_EQ(packets[before].link_before, Link::kOpen);
  ExpectStaysStopped(*sim_);
  EXPECT_TRUE(sim_->WatchdogWakes().empty());
}

TEST_F(P2osBaseTest, SilenceWhileDrivingStopsTheRobotAndReconnectingNeverResumes) {
  Start();
  base_->SetVelocity(0.2, 0);
  ASSERT_TRUE(WaitUntil([&] { return sim_->VelocityMmPerS() > 190; }, 2));
  sim_->SetSilent(true);  // the robot still hears us but sends no SIPs
  ASSERT_TRUE(WaitUntil([&] { return !base_->Health().connected; }, 2));
  EXPECT_THAT(base_->Health().last_error, ::testing::HasSubstr("no SIP"));
  // The reconnect attempts begin with zero motion, which the robot hears: it stops.
  ASSERT_TRUE(WaitUntil([&] { return sim_->VelocityMmPerS() == 0; }, 2));
  EXPECT_EQ(sim_->SetpointMmPerS(), 0);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  sim_->SetSilent(false);
  ASSERT_TRUE(WaitUntil([&] { return base_->Health().connected; }, 5)) << base_->Health().last_error;
  ExpectStaysStopped(*sim_);
}

// A cut wire: the pty stays, nothing gets through either way; the robot's watchdog stops it. The
// link comes back at different points of the driver's reconnect attempts (their SYNC0 retries
// included, each of which a still-open robot takes as a PULSE).
TEST_F(P2osBaseTest, CutLinkWhileDrivingNeverResumesTheOldSetpointWhenItComesBack) {
  Start();
  for (const int restore_ms : {150, 450}) {
    SCOPED_TRACE(restore_ms);
    base_->SetVelocity(0.2, 0);
    ASSERT_TRUE(WaitUntil([&] { return sim_->VelocityMmPerS() > 190; }, 2));
    const size_t wakes_before = sim_->WatchdogWakes().size();
    sim_->SetDeaf(true);
    sim_->SetSilent(true);
    ASSERT_TRUE(WaitUntil([&] { return !base_->Health().connected; }, 2));
    ASSERT_TRUE(WaitUntil([&] { return sim_->WatchdogTripped() && sim_->VelocityMmPerS() == 0; }, 2));
    EXPECT_NEAR(sim_->SetpointMmPerS(), 200, 1e-9);  // what the robot would resume
    std::this_thread::sleep_for(std::chrono::milliseconds(restore_ms));
    sim_->SetDeaf(false);
    sim_->SetSilent(false);
    ASSERT_TRUE(WaitUntil([&] { return base_->Health().connected; }, 5)) << base_->Health().last_error;
    ExpectStaysStopped(*sim_);
    ASSERT_GT(sim_->WatchdogWakes().size(), wakes_before);
  }
}

// A clock whose Now() blocks while paused: the link thread reads it for every SIP, so pausing it
// stalls the driver's own thread (as a stopped process or an overloaded machine would) while the
// robot runs on, trips its watchdog and queues its SIPs.
class StallingClock final : public Clock {
 public:
  Seconds Now() const override {
    std::unique_lock lock(mutex_);
    resumed_.wait(lock, [&] { return !paused_; });
    return steady_->Now();
  }
  void SleepFor(Seconds duration) const override { steady_->SleepFor(duration); }
  Seconds ToRealTime(Seconds duration) const override { return duration; }
  void Pause() {
    std::lock_guard lock(mutex_);
    paused_ = true;
  }
  void Resume() {
    {
      std::lock_guard lock(mutex_);
      paused_ = false;
    }
    resumed_.notify_all();
  }

 private:
  std::shared_ptr<Clock> steady_ = MakeSteadyClock();
  mutable std::mutex mutex_;
  mutable std::condition_variable resumed_;
  bool paused_ = false;
};

TEST_F(P2osBaseTest, OwnStallWhileDrivingNeverResumesTheOldSetpoint) {
  auto clock = std::make_shared<StallingClock>();
  sim_ = std::make_unique<P2osSimulator>(FastSimulator(), MakeSteadyClock());
  base_ = std::make_unique<P2osBase>(FastDriver(sim_->Path()), clock);
  base_->Open();
  ASSERT_TRUE(FirstAttemptDone(*base_));
  ASSERT_TRUE(base_->Health().connected) << base_->Health().last_error;
  base_->SetVelocity(0.2, 0);
  ASSERT_TRUE(WaitUntil([&] { return sim_->VelocityMmPerS() > 190; }, 2));
  clock->Pause();
  // The robot hears nothing for its 0.5 s watchdog; the driver's 1 s max_send_gap passes too.
  std::this_thread::sleep_for(std::chrono::milliseconds(1200));
  EXPECT_TRUE(sim_->WatchdogTripped());
  EXPECT_NEAR(sim_->SetpointMmPerS(), 200, 1e-9);
  const size_t before = sim_->ReceivedPackets().size();
  clock->Resume();
  ASSERT_TRUE(WaitUntil([&] { return sim_->ReceivedPackets().size() >= before + 3; }, 1));
  ExpectStaysStopped(*sim_);
  const auto packets = sim_->ReceivedPackets();
  EXPECT_EQ(packets[before].command.command, kStop);
  for (size_t i = before; i < before + 3; ++i) EXPECT_TRUE(IsZeroMotion(packets[i].command)) << i;
  ASSERT_EQ(sim_->WatchdogWakes().size(), 1u);
  EXPECT_THAT(base_->Health().last_error, ::testing::HasSubstr("max_send_gap"));
  EXPECT_TRUE(base_->Health().connected);  // the link itself was fine
  // A new command drives again.
  base_->SetVelocity(0.2, 0);
  EXPECT_TRUE(WaitUntil([&] { return sim_->VelocityMmPerS() > 190; }, 2));
}

TEST_F(P2osBaseTest, OpenOnASilentRobotReturnsAtOnceAndEachAttemptIsBounded) {
  sim_ = std::make_unique<P2osSimulator>(FastSimulator(), MakeSteadyClock());
  sim_->SetSilent(true);
  P2osOptions options = FastDriver(sim_->Path());
  options.connect_timeout = Seconds(0.5);  // 4 attempts of 0.2 s would take 0.8 s
  base_ = std::make_unique<P2osBase>(options, MakeSteadyClock());
  const auto start = std::chrono::steady_clock::now();
  base_->Open();
  EXPECT_LT(SecondsSince(start), 0.2);  // a thread start; the attempt itself takes 0.5 s
  EXPECT_THROW(base_->SetVelocity(0.1, 0), DriverError);
  ASSERT_TRUE(WaitUntil([&] { return base_->Health().errors > 0; }, 2));
  const double first_failure_s = SecondsSince(start);
  EXPECT_GT(first_failure_s, 0.45);
  EXPECT_LT(first_failure_s, 0.75);
  EXPECT_THAT(base_->Health().last_error, ::testing::HasSubstr("within connect_timeout 0.50 s"));
  // Closing in the middle of an attempt interrupts it.
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  EXPECT_LT(SecondsToRun([&] { base_.reset(); }), 0.3);
}

TEST(P2osOptions, ConfigKeysMapToOptions) {
  constexpr const char* kConfig = R"([base]
port = "/dev/ttyS0"
subclass = "p2at8"
keepalive_period_s = 0.3
max_angular_deg_s = 45
connect_timeout_s = 2.5
max_send_gap_s = 0.8
)";
  auto doc = ConfigDocument::Parse(kConfig, "hw.toml");
  const P2osOptions options = ReadP2osOptions(doc.Root().Section("base"));
  EXPECT_DOUBLE_EQ(options.connect_timeout.count(), 2.5);
  EXPECT_DOUBLE_EQ(options.max_send_gap.count(), 0.8);
  EXPECT_EQ(options.serial.path, "/dev/ttyS0");
  EXPECT_EQ(options.subclass, "p2at8");
  EXPECT_DOUBLE_EQ(options.keepalive_period.count(), 0.3);
  EXPECT_NEAR(options.max_angular_radps, 45 * std::numbers::pi / 180, 1e-12);
  auto bad = ConfigDocument::Parse("[base]\nport = \"/dev/ttyS0\"\nkeepalive_period_s = 0.8\n", "hw.toml");
  EXPECT_THAT(
      ::robotd::test_support::ErrorOf<ConfigError>([&] { ReadP2osOptions(bad.Root().Section("base")); }),
      ::testing::HasSubstr("base.keepalive_period_s"));
  auto short_gap = ConfigDocument::Parse("[base]\nport = \"/dev/ttyS0\"\nmax_send_gap_s = 0.2\n", "hw.toml");
  EXPECT_THAT(::robotd::test_support::ErrorOf<ConfigError>(
                  [&] { ReadP2osOptions(short_gap.Root().Section("base")); }),
              ::testing::HasSubstr("max_send_gap"));
  auto long_connect =
      ConfigDocument::Parse("[base]\nport = \"/dev/ttyS0\"\nconnect_timeout_s = 90\n", "hw.toml");
  EXPECT_THAT(::robotd::test_support::ErrorOf<ConfigError>(
                  [&] { ReadP2osOptions(long_connect.Root().Section("base")); }),
              ::testing::HasSubstr("base.connect_timeout_s"));
}

}  // namespace p2os_base_test
}  // namespace robotd::drivers
