// The access rules of docs/security.md on the real daemon, through robotctl: the allow list, the
// read-only socket, the folders commands may name, and a typo in the allow list stopping start-up.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "tests/integration/support/daemon_under_test.h"

namespace robotd {
namespace security_end_to_end_test {

using nlohmann::json;
using std::chrono::milliseconds;
using test_support::kRobotctl;
using test_support::kRobotd;

class Security : public test_support::DaemonTest {
 protected:
  void WriteConfig(const std::string& daemon_keys) {
    std::ofstream(config_)
        << "[daemon]\n"
        << daemon_keys << "\n[camera]\ndriver = \"pattern\"\nrate_hz = 30\nwidth_px = 320\n"
        << "height_px = 240\n[ptu]\ndriver = \"sim\"\n[base]\ndriver = \"sim\"\n[sim]\nworld = \""
        << ROBOTD_SOURCE_DIR << "/config/worlds/square_room.toml\"\n"
        << "[recognition]\nenabled = false\n";
  }
  // robotctl on the read-only socket.
  test_support::CommandResult ReadOnlyCtl(std::vector<std::string> args) {
    args.insert(args.begin(), {kRobotctl, "--socket", read_only_socket_.string()});
    return test_support::RunCommand(args, dir_.path());
  }
  std::filesystem::path read_only_socket_ = dir_ / "ro" / "robotd-ro.sock";
};

TEST_F(Security, TheAllowListAndTheReadOnlySocketRefuseWhatTheyShould) {
  WriteConfig("read_only_socket = \"" + read_only_socket_.string() +
              "\"\nallowed_commands = [\"map.*\", \"ptu.*\"]\n" + "file_dirs = [\"" +
              (dir_ / "pictures").string() + "\"]");
  StartDaemon();
  // The allow list: manual driving is not in it, stopping always is.
  const auto drive = Ctl({"base", "drive", "--linear", "0.2", "--duration", "0.3"});
  EXPECT_EQ(drive.exit_code, 1);
  EXPECT_NE(drive.err.find("not in this daemon's daemon.allowed_commands"), std::string::npos) << drive.err;
  EXPECT_EQ(Ctl({"base", "stop"}).exit_code, 0);
  EXPECT_EQ(Ctl({"map", "list"}).exit_code, 0);
  EXPECT_EQ(Ctl({"status"}).exit_code, 0);
  const auto commands = Ctl({"commands"});
  EXPECT_NE(commands.out.find("base.drive [not allowed here]"), std::string::npos) << commands.out;
  EXPECT_NE(commands.out.find("map.list [read-only]"), std::string::npos) << commands.out;

  // map.render writes only inside data_dir or file_dirs; a path that climbs out is refused.
  std::filesystem::create_directories(dir_ / "pictures");
  EXPECT_EQ(Ctl({"map", "render", "--path", (dir_ / "pictures" / "map.png").string()}).exit_code, 0);
  EXPECT_TRUE(std::filesystem::exists(dir_ / "pictures" / "map.png"));
  const auto outside = Ctl({"map", "render", "--path", (dir_ / "pictures" / ".." / "map.png").string()});
  EXPECT_EQ(outside.exit_code, 1);
  EXPECT_NE(outside.err.find("outside the folders commands may use"), std::string::npos) << outside.err;
  EXPECT_FALSE(std::filesystem::exists(dir_ / "map.png"));

  // The read-only socket: reports run, nothing that changes anything does.
  const auto status = ReadOnlyCtl({"--json", "status"});
  ASSERT_EQ(status.exit_code, 0) << status.err;
  EXPECT_TRUE(json::parse(status.out)["ok"].get<bool>());
  EXPECT_EQ(ReadOnlyCtl({"ptu", "status"}).exit_code, 0);
  for (const std::vector<std::string>& args : std::vector<std::vector<std::string>>{
           {"ptu", "move", "--pan", "10"}, {"base", "stop"}, {"map", "render"}}) {
    const auto refused = ReadOnlyCtl(args);
    EXPECT_EQ(refused.exit_code, 1) << args[0] << " " << args[1];
    EXPECT_NE(refused.err.find("read-only socket"), std::string::npos) << refused.err;
  }
  // The main socket still moves the unit.
  EXPECT_EQ(Ctl({"ptu", "move", "--pan", "10", "--wait"}).exit_code, 0);
  StopDaemon();
  EXPECT_FALSE(std::filesystem::exists(read_only_socket_));
}

TEST_F(Security, AnAllowListEntryThatMatchesNoCommandStopsStartUp) {
  WriteConfig("allowed_commands = [\"map.*\", \"gotoo\"]");
  test_support::BackgroundProcess robotd({kRobotd, "--config", config_.string(), "--socket", socket_,
                                          "--data-dir", (dir_ / "data").string(), "--log-target", "stderr"},
                                         dir_ / "robotd.log");
  const auto status = robotd.Wait(milliseconds(10000));
  ASSERT_TRUE(status.has_value());
  EXPECT_EQ(*status, 2);
  EXPECT_NE(Log().find("daemon.allowed_commands: \"gotoo\" matches no command"), std::string::npos) << Log();
  EXPECT_NE(Log().find(config_.string()), std::string::npos) << Log();
  EXPECT_FALSE(std::filesystem::exists(socket_));
  // --check-config finds it too (it builds the daemon's parts, which name the commands), and
  // passes once the entry is fixed.
  const auto check =
      test_support::RunCommand({kRobotd, "--config", config_.string(), "--check-config"}, dir_.path());
  EXPECT_EQ(check.exit_code, 2) << check.out << check.err;
  EXPECT_NE(check.err.find("daemon.allowed_commands: \"gotoo\" matches no command"), std::string::npos)
      << check.err;
  WriteConfig("allowed_commands = [\"map.*\", \"goto\"]");
  const auto fixed =
      test_support::RunCommand({kRobotd, "--config", config_.string(), "--check-config"}, dir_.path());
  EXPECT_EQ(fixed.exit_code, 0) << fixed.out << fixed.err;
  EXPECT_NE(fixed.out.find(": OK"), std::string::npos) << fixed.out;
  EXPECT_FALSE(std::filesystem::exists(socket_));
}

}  // namespace security_end_to_end_test
}  // namespace robotd
