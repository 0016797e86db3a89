#include "daemon/daemon_config.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>

#include "tests/daemon/support/config_file_test.h"
#include "support/error_of.h"
#include "support/temp_dir.h"

namespace robotd {
namespace daemon_config_test {

using DaemonConfigTest = test_support::ConfigFileTest;

TEST_F(DaemonConfigTest, ShippedDefaultConfigLoads) {
  LoadedConfig loaded = LoadConfig(std::filesystem::path(ROBOTD_SOURCE_DIR) / "config" / "robotd.toml", {});
  EXPECT_NE(loaded.drivers.camera, nullptr);
  EXPECT_FALSE(loaded.config.server.socket_path.empty());
  EXPECT_FALSE(loaded.config.data_dir.empty());
}

TEST_F(DaemonConfigTest, HardwareExampleSelectsTheRealDrivers) {
  // Constructing drivers touches no device, so the example validates on any machine.
  LoadedConfig loaded = LoadConfig(std::filesystem::path(ROBOTD_SOURCE_DIR) / "config" / "hardware.toml", {});
  EXPECT_EQ(loaded.drivers.camera->Kind(), "iidc");
  ASSERT_NE(loaded.drivers.pan_tilt, nullptr);
  EXPECT_EQ(loaded.drivers.pan_tilt->Kind(), "ptu46");
  ASSERT_NE(loaded.drivers.base, nullptr);
  EXPECT_EQ(loaded.drivers.base->Kind(), "p2os");
  ASSERT_NE(loaded.drivers.heading, nullptr);
  EXPECT_EQ(loaded.drivers.heading->Kind(), "odometry");
  EXPECT_FALSE(loaded.config.allow_shutdown);
}

TEST_F(DaemonConfigTest, EmptyFileGivesDefaults) {
  LoadedConfig loaded = LoadConfig(Write(""), {});
  EXPECT_EQ(loaded.config.log_level, "info");
  EXPECT_TRUE(loaded.config.allow_shutdown);
  EXPECT_EQ(loaded.config.server.max_clients, 64u);
}

TEST_F(DaemonConfigTest, ReadsValuesAndOverridesWin) {
  const auto path = Write("[daemon]\nsocket = \"/tmp/a.sock\"\nlog_level = \"debug\"\nallow_shutdown = false\n"
                          "[scheduler]\nframe_budget_ms = 20\n");
  LoadedConfig loaded = LoadConfig(path, {});
  EXPECT_EQ(loaded.config.server.socket_path, "/tmp/a.sock");
  EXPECT_EQ(loaded.config.log_level, "debug");
  EXPECT_FALSE(loaded.config.allow_shutdown);
  EXPECT_DOUBLE_EQ(loaded.config.scheduler.frame_budget_ms, 20);
  ConfigOverrides overrides;
  overrides.socket_path = "/tmp/b.sock";
  overrides.log_level = "warn";
  overrides.data_dir = "/tmp/data";
  loaded = LoadConfig(path, overrides);
  EXPECT_EQ(loaded.config.server.socket_path, "/tmp/b.sock");
  EXPECT_EQ(loaded.config.log_level, "warn");
  EXPECT_EQ(loaded.config.data_dir, "/tmp/data");
  overrides.log_level = "loud";
  EXPECT_THROW(LoadConfig(path, overrides), ConfigError);
}

TEST_F(DaemonConfigTest, ReadsTheRecognitionSection) {
  LoadedConfig loaded = LoadConfig(Write(""), {});
  EXPECT_EQ(loaded.config.recognition.policy, "sift");
  EXPECT_EQ(loaded.config.recognition.objects, "objects.rdb");
  EXPECT_EQ(loaded.config.scheduler.workers, 0);
  loaded = LoadConfig(Write("[recognition]\npolicy = \"both\"\nobjects = \"models/o.rdb\"\nworkers = 3\n"
                            "vocabulary_tree = \"/abs/t.vt\"\nbuild_from_world = false\n"),
                      {});
  EXPECT_EQ(loaded.config.recognition.policy, "both");
  EXPECT_EQ(ModelPath("/data", loaded.config.recognition.objects), "/data/models/o.rdb");
  EXPECT_EQ(ModelPath("/data", loaded.config.recognition.vocabulary_tree), "/abs/t.vt");
  EXPECT_FALSE(loaded.config.recognition.build_from_world);
  EXPECT_EQ(loaded.config.scheduler.workers, 3);
  EXPECT_THAT(ErrorOf("[recognition]\npolicy = \"fast\"\n"), ::testing::HasSubstr("recognition.policy"));
  EXPECT_THAT(ErrorOf("[recognition]\nworkers = 100\n"), ::testing::HasSubstr("recognition.workers"));
  EXPECT_THAT(ErrorOf("[recognition]\nobjects = \"\"\n"), ::testing::HasSubstr("objects"));
}

TEST_F(DaemonConfigTest, ReadsTheHomeVectorSource) {
  EXPECT_EQ(LoadConfig(Write(""), {}).config.goto_options.vector_source, GotoOptions::VectorSource::kEssential);
  EXPECT_EQ(LoadConfig(Write("[navigation.homing]\nhome_vector = \"alv\"\n"), {}).config.goto_options.vector_source,
            GotoOptions::VectorSource::kAlv);
  EXPECT_EQ(LoadConfig(Write("[navigation.homing]\nhome_vector = \"matched_alv\"\n"), {})
                .config.goto_options.vector_source,
            GotoOptions::VectorSource::kMatchedAlv);
  EXPECT_THAT(ErrorOf("[navigation.homing]\nhome_vector = \"sonar\"\n"),
              ::testing::HasSubstr("navigation.homing.home_vector"));
}

TEST_F(DaemonConfigTest, EachErrorKindNamesFileLineAndKey) {
  const std::string file = (dir_ / "robotd.toml").string();
  std::string error = ErrorOf("[daemon]\nlog_levle = \"debug\"\n");
  EXPECT_NE(error.find(file + ":2:"), std::string::npos) << error;
  EXPECT_NE(error.find("daemon.log_levle: unknown key"), std::string::npos) << error;

  error = ErrorOf("[daemon]\nallow_shutdown = \"yes\"\n");
  EXPECT_NE(error.find("daemon.allow_shutdown: must be true or false, got a string"), std::string::npos) << error;

  error = ErrorOf("[scheduler]\n\nstats_period_s = -1\n");
  EXPECT_NE(error.find(file + ":3:"), std::string::npos) << error;
  EXPECT_NE(error.find("scheduler.stats_period_s: must be in [0.05, 3600], got -1"), std::string::npos) << error;

  error = ErrorOf("[daemon]\nlog_level = \"loud\"\n");
  EXPECT_NE(error.find("must be one of \"trace\""), std::string::npos) << error;

  error = ErrorOf("[camera]\ndriver = \"nonesuch\"\n");
  EXPECT_NE(error.find("camera.driver: must be one of"), std::string::npos) << error;

  error = ErrorOf("[daemon\n");
  EXPECT_NE(error.find("TOML syntax error"), std::string::npos) << error;

  error = ErrorOf("[robot]\nname = \"r2\"\n");
  EXPECT_NE(error.find("robot: unknown key"), std::string::npos) << error;
}

TEST_F(DaemonConfigTest, MissingFileIsAClearError) {
  EXPECT_THAT(::robotd::test_support::ErrorOf<ConfigError>([&] { LoadConfig(dir_ / "absent.toml", {}); }),
              ::testing::HasSubstr("absent.toml: cannot open"));
}

TEST(ChangedKeys, ListsAddedRemovedAndChanged) {
  auto changed = ChangedKeys({{"a", "1"}, {"b", "2"}, {"c", "3"}}, {{"a", "1"}, {"b", "5"}, {"d", "4"}});
  EXPECT_EQ(changed, (std::vector<std::string>{"b", "c", "d"}));
}

}  // namespace daemon_config_test
}  // namespace robotd
