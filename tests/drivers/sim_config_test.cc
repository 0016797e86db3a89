// Configuration of the simulated drivers through the driver factory: one world and one clock for
// all sim drivers, world paths relative to the config file, errors naming file:line:key, and the
// shipped default configuration running on the multi-room world.
#include "drivers/sim/sim_config.h"

#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <toml++/toml.h>

#include "drivers/driver_set.h"
#include "drivers/sim/simulation.h"
#include "support/temp_dir.h"

namespace robotd::drivers {
namespace sim_config_test {

void Write(const std::filesystem::path& path, const std::string& text) {
  std::filesystem::create_directories(path.parent_path());
  std::ofstream out(path);
  out << text;
}

const char* kWorld = R"(
[textures.plain]
procedural = "plaster"
[[walls]]
points = [[0, 0], [5, 0], [5, 5], [0, 5]]
closed = true
texture = "plain"
[[spots]]
name = "a"
position = [1, 1]
[[spots]]
name = "b"
position = [4, 4]
yaw_deg = 180
)";

TEST(SimConfig, AllSimDriversShareOneWorldAndClock) {
  const test_support::TempDir dir;
  Write(dir / "worlds" / "box.toml", kWorld);
  Write(dir / "robotd.toml", R"(
[camera]
driver = "sim"
width_px = 160
height_px = 120
rate_hz = 15
[ptu]
driver = "sim"
speed_steps_s = 500
[base]
driver = "sim"
wheel_slip = 0.02
[heading]
driver = "sim"
noise_deg = 0
[sim]
world = "worlds/box.toml"
time_scale = 4
start_spot = "b"
)");
  ConfigDocument doc = ConfigDocument::Load(dir / "robotd.toml");
  DriverSet set = MakeDrivers(doc.Root());
  EXPECT_NO_THROW(doc.RejectUnknownKeys());
  ASSERT_TRUE(set.simulation);
  EXPECT_EQ(set.clock, set.simulation->clock());
  EXPECT_EQ(set.camera->Kind(), "sim");
  ASSERT_TRUE(set.pan_tilt && set.base && set.heading);
  EXPECT_EQ(set.pan_tilt->Kind(), "sim");
  EXPECT_EQ(set.base->Kind(), "sim");
  EXPECT_EQ(set.heading->Kind(), "sim");
  EXPECT_EQ(set.camera->Info().width_px, 160);
  EXPECT_DOUBLE_EQ(set.simulation->options().base.wheel_slip, 0.02);
  EXPECT_DOUBLE_EQ(set.simulation->options().pan_tilt.speed_steps_s, 500);
  EXPECT_DOUBLE_EQ(set.simulation->TrueBasePose().x_m, 4);
  set.heading->Open();
  EXPECT_NEAR(*set.heading->YawRad(), 3.14159265, 1e-6);
  // The clock runs at 4x: a short real wait is four times as long in simulated time.
  const Seconds before = set.clock->Now();
  set.clock->SleepFor(Seconds(0.2));
  EXPECT_GE((set.clock->Now() - before).count(), 0.2);
  EXPECT_NEAR(set.clock->ToRealTime(Seconds(1)).count(), 0.25, 1e-12);
}

void ExpectConfigError(const std::string& config, const std::string& fragment) {
  const test_support::TempDir dir;
  Write(dir / "worlds" / "box.toml", kWorld);
  Write(dir / "robotd.toml", config);
  try {
    ConfigDocument doc = ConfigDocument::Load(dir / "robotd.toml");
    DriverSet set = MakeDrivers(doc.Root());
    doc.RejectUnknownKeys();
    ADD_FAILURE() << "no error for:\n" << config;
  } catch (const ConfigError& error) {
    EXPECT_NE(std::string(error.what()).find(fragment), std::string::npos) << error.what();
  }
}

TEST(SimConfig, ErrorsNameTheKey) {
  ExpectConfigError("[camera]\ndriver = \"sim\"\n[sim]\nworld = \"worlds/none.toml\"\n", "sim.world: cannot open world file");
  ExpectConfigError("[camera]\ndriver = \"sim\"\n[sim]\nworld = \"worlds/box.toml\"\ntime_scale = 0\n",
                    "robotd.toml:5:14: sim.time_scale: must be in");
  ExpectConfigError("[camera]\ndriver = \"sim\"\n[sim]\nworld = \"worlds/box.toml\"\nstart_spot = \"c\"\n",
                    "sim.start_spot: world");
  ExpectConfigError("[camera]\ndriver = \"sim\"\nnoise_sigma = -1\n[sim]\nworld = \"worlds/box.toml\"\n",
                    "camera.noise_sigma: must be in");
  ExpectConfigError("[camera]\ndriver = \"sim\"\n[sim]\nworld = \"worlds/box.toml\"\ntime_scael = 2\n",
                    "sim.time_scael: unknown key");
  ExpectConfigError("[base]\ndriver = \"sim\"\nwheel_slip = 0.9\n[sim]\nworld = \"worlds/box.toml\"\n",
                    "base.wheel_slip: must be in");
}

TEST(SimConfig, SimSectionIsIgnoredWithoutSimDrivers) {
  ConfigDocument doc = ConfigDocument::Parse("[camera]\ndriver = \"pattern\"\n[sim]\nworld = \"nowhere.toml\"\n", "x.toml");
  DriverSet set = MakeDrivers(doc.Root());
  EXPECT_FALSE(set.simulation);
  EXPECT_NO_THROW(doc.RejectUnknownKeys());
}

TEST(SimConfig, DefaultConfigurationRunsTheMultiRoomWorld) {
  const std::filesystem::path file = std::filesystem::path(ROBOTD_SOURCE_DIR) / "config" / "robotd.toml";
  ConfigDocument doc = ConfigDocument::Load(file);
  ConfigSection root = doc.Root();
  // Sections the drivers do not read belong to other parts of the daemon.
  for (const auto& [key, node] : toml::parse_file(file.string())) {
    const std::string name(key.str());
    if (name != "camera" && name != "ptu" && name != "base" && name != "heading" && name != "sim") root.Ignore(name);
  }
  DriverSet set = MakeDrivers(root);
  EXPECT_NO_THROW(doc.RejectUnknownKeys());
  ASSERT_TRUE(set.simulation);
  EXPECT_EQ(set.simulation->world().name, "multi-room floor");
  EXPECT_EQ(set.camera->Kind(), "sim");
  ASSERT_TRUE(set.pan_tilt && set.base && set.heading);
  set.camera->Open();
  set.pan_tilt->Open();
  const std::optional<Frame> frame = set.camera->Grab(Seconds(1));
  ASSERT_TRUE(frame.has_value());
  EXPECT_EQ(frame->image.size(), cv::Size(640, 480));
  EXPECT_TRUE(frame->ptu_at_exposure.has_value());
}

}  // namespace sim_config_test
}  // namespace robotd::drivers
