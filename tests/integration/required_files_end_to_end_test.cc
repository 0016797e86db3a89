// Data files the configuration requires (issue 17): with `[navigation] map_required` or
// `[recognition] models_required`, robotd refuses to start when the file is missing, truncated,
// corrupt or of another version, naming the file and the reason, and leaves the file as it was;
// without them it starts without the file.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "core/atomic_file.h"
#include "support/object_models.h"
#include "support/wait_until.h"
#include "tests/integration/support/daemon_under_test.h"

namespace robotd {
namespace required_files_end_to_end_test {

class RequiredFiles : public test_support::DaemonTest {
 protected:
  void WriteConfig(const std::string& extra) {
    std::ofstream(config_) << "[camera]\ndriver = \"pattern\"\nrate_hz = 30\nwidth_px = 320\nheight_px = 240\n"
                           << extra;
  }
  // Runs robotd until it exits (at most 20 s); its exit status, or -1 when it kept running.
  int RunUntilExit() {
    test_support::BackgroundProcess robotd({test_support::kRobotd, "--config", config_.string(), "--socket", socket_,
                                            "--data-dir", (dir_ / "data").string(), "--log-target", "stderr"},
                                           dir_ / "robotd.log");
    const auto status = robotd.Wait(std::chrono::seconds(20));
    return status ? *status : -1;
  }
  std::filesystem::path Data(const std::string& name) {
    std::filesystem::create_directories(dir_ / "data");
    return dir_ / "data" / name;
  }
};

TEST_F(RequiredFiles, ARequiredMapThatIsMissingOrBrokenStopsStartUpNamingIt) {
  WriteConfig("[recognition]\nenabled = false\n[navigation]\nmap_required = true\n");
  const std::filesystem::path map = Data("map.rbtmap");
  EXPECT_EQ(RunUntilExit(), 1);
  EXPECT_NE(Log().find(map.string() + " does not exist"), std::string::npos) << Log();

  WriteFileAtomically(map, "RBDTOMAP\x01");  // cut inside the header
  EXPECT_EQ(RunUntilExit(), 1);
  EXPECT_NE(Log().find("map_required"), std::string::npos) << Log();
  EXPECT_NE(Log().find(map.string() + ": truncated"), std::string::npos) << Log();
  EXPECT_EQ(ReadWholeFile(map), "RBDTOMAP\x01");
}

TEST_F(RequiredFiles, RequiredModelsThatDoNotLoadStopStartUpNamingThem) {
  const std::filesystem::path objects = Data("objects.rdb");
  WriteFileAtomically(objects, std::string("RDSIFTDB") + std::string(20, '\0'));  // version 0
  WriteConfig("[recognition]\npolicy = \"sift\"\nmodels_required = true\n");
  EXPECT_EQ(RunUntilExit(), 1);
  EXPECT_NE(Log().find("models_required"), std::string::npos) << Log();
  EXPECT_NE(Log().find(objects.string() + ": unsupported format version 0"), std::string::npos) << Log();
  EXPECT_EQ(ReadWholeFile(objects).size(), 28u);
}

// With models_required, a selector table that does not load stops start-up too (read once, by the
// scheduler that runs on it).
TEST_F(RequiredFiles, ARequiredSelectorTableThatDoesNotLoadStopsStartUpNamingIt) {
  test_support::OnePosterDatabase().Save(Data("objects.rdb"));
  const std::filesystem::path table = Data("selector.table");
  WriteFileAtomically(table, "garbage");
  WriteConfig(
      "[recognition]\npolicy = \"sift\"\nmodels_required = true\nselector_table = \"selector.table\"\n");
  EXPECT_EQ(RunUntilExit(), 1);
  EXPECT_NE(Log().find("the selector table is required ([recognition] models_required)"), std::string::npos)
      << Log();
  EXPECT_NE(Log().find(table.string()), std::string::npos) << Log();
  EXPECT_EQ(ReadWholeFile(table), "garbage");
}

// Good required models are loaded once, before the socket opens, by the store recognition runs
// on: the first status already has them, and the model thread does not read them again.
TEST_F(RequiredFiles, RequiredModelsThatLoadAreReadOnceBeforeTheSocketOpens) {
  test_support::OnePosterDatabase().Save(Data("objects.rdb"));
  WriteConfig("[recognition]\npolicy = \"sift\"\nmodels_required = true\n");
  StartDaemon();
  const nlohmann::json status = nlohmann::json::parse(Ctl({"--json", "status"}).out)["result"];
  const nlohmann::json& models = status["recognition"];
  EXPECT_EQ(models["state"], "ready") << status.dump();
  EXPECT_EQ(models["generation"], 1) << status.dump();
  EXPECT_EQ(models["sift_objects"], 1) << status.dump();
  StopDaemon();
  const std::string log = Log();
  const size_t first = log.find("recognition models loaded (generation 1");
  ASSERT_NE(first, std::string::npos) << log;
  EXPECT_EQ(log.find("recognition models loaded", first + 1), std::string::npos) << log;
}

TEST_F(RequiredFiles, WithoutRequiredTheDaemonStartsWithoutTheBrokenFiles) {
  WriteFileAtomically(Data("map.rbtmap"), "garbage");
  WriteFileAtomically(Data("objects.rdb"), "garbage");
  WriteConfig("[recognition]\npolicy = \"sift\"\n");
  StartDaemon();
  // The model thread loads in the background: the status names the file once it tried.
  std::string status;
  EXPECT_TRUE(test_support::WaitUntil([&] {
    status = Ctl({"--json", "status"}).out;
    return status.find("objects.rdb") != std::string::npos;
  }, 20.0, std::chrono::milliseconds(100))) << status;
  auto add = Ctl({"map", "link", "a", "b"});
  EXPECT_NE(add.exit_code, 0);  // the broken map is not replaced
  StopDaemon();
  EXPECT_EQ(ReadWholeFile(dir_ / "data" / "map.rbtmap"), "garbage");
  EXPECT_EQ(ReadWholeFile(dir_ / "data" / "objects.rdb"), "garbage");
}

}  // namespace required_files_end_to_end_test
}  // namespace robotd
