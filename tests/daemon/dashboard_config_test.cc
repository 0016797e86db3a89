#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>

#include "daemon/daemon_config.h"
#include "tests/daemon/support/config_file_test.h"
#include "support/temp_dir.h"

namespace robotd {
namespace dashboard_config_test {

class DashboardConfigTest : public test_support::ConfigFileTest {
 protected:
  DashboardConfigTest() {
    prefix_ = "[daemon]\ndata_dir = \"" + (dir_ / "data").string() + "\"\n";
    construct_drivers_ = false;
  }
};

TEST_F(DashboardConfigTest, OffUnlessListenIsGiven) {
  EXPECT_FALSE(CheckConfig(Write(""), {}).dashboard.enabled);
  EXPECT_FALSE(CheckConfig(Write("[dashboard]\nlisten = \"\"\n"), {}).dashboard.enabled);
}

TEST_F(DashboardConfigTest, ReadsTheSection) {
  const DaemonConfig config =
      CheckConfig(Write("[dashboard]\nlisten = \"127.0.0.1:9090\"\ntoken_file = \"t.token\"\n"
                        "frame_rate_hz = 2\njpeg_quality = 60\nmax_streams = 2\n"),
                  {});
  EXPECT_TRUE(config.dashboard.enabled);
  EXPECT_EQ(config.dashboard.host, "127.0.0.1");
  EXPECT_EQ(config.dashboard.port, 9090);
  EXPECT_EQ(config.dashboard.token_file, dir_ / "data" / "t.token");
  EXPECT_DOUBLE_EQ(config.dashboard.frames.max_rate_hz, 2);
  EXPECT_EQ(config.dashboard.frames.jpeg_quality, 60);
  EXPECT_EQ(config.dashboard.max_streams, 2);
  EXPECT_EQ(CheckConfig(Write("[dashboard]\nlisten = \"[::1]:0\"\n"), {}).dashboard.host, "::1");
}

TEST_F(DashboardConfigTest, ErrorsNameFileLineAndKey) {
  std::string error = ErrorOf("[dashboard]\nlisten = \"8080\"\n");
  EXPECT_THAT(error, ::testing::HasSubstr("robotd.toml:4"));
  EXPECT_THAT(error, ::testing::HasSubstr("dashboard.listen"));
  EXPECT_THAT(ErrorOf("[dashboard]\nlisten = \"127.0.0.1:99999\"\n"),
              ::testing::HasSubstr("dashboard.listen"));
  EXPECT_THAT(ErrorOf("[dashboard]\nlisten = \"0.0.0.0:8080\"\n"), ::testing::HasSubstr("allow_remote"));
  EXPECT_EQ(ErrorOf("[dashboard]\nlisten = \"0.0.0.0:8080\"\nallow_remote = true\n"), "");
  EXPECT_THAT(ErrorOf("[dashboard]\nlisten = \"127.0.0.1:8080\"\nframe_rate_hz = 100\n"),
              ::testing::HasSubstr("dashboard.frame_rate_hz"));
  EXPECT_THAT(ErrorOf("[dashboard]\nlisten = \"127.0.0.1:8080\"\ntoken = 5\n"),
              ::testing::HasSubstr("dashboard.token"));
  EXPECT_THAT(ErrorOf("[dashboard]\nlisten = \"127.0.0.1:8080\"\nthreads = 4\nmax_streams = 3\n"),
              ::testing::HasSubstr("threads"));
  EXPECT_THAT(ErrorOf("[dashboard]\nlisen = \"127.0.0.1:8080\"\n"), ::testing::HasSubstr("lisen"));
}

TEST_F(DashboardConfigTest, ShippedSimulatedConfigTurnsTheDashboardOnAtLoopback) {
  const DaemonConfig config =
      CheckConfig(std::filesystem::path(ROBOTD_SOURCE_DIR) / "config" / "robotd.toml", {});
  EXPECT_TRUE(config.dashboard.enabled);
  EXPECT_EQ(config.dashboard.host, "127.0.0.1");
  EXPECT_FALSE(config.dashboard.allow_remote);
  EXPECT_FALSE(config.dashboard.token_file.empty());
}

}  // namespace dashboard_config_test
}  // namespace robotd
