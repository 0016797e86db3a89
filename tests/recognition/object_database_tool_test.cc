// robotd-objects, the object database tool, run as a user would: add, list, remove, and every
// failure leaving the file as it was.
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "core/atomic_file.h"
#include "perception/sift_recognition/object_database.h"
#include "support/process.h"
#include "support/temp_dir.h"

namespace robotd {
namespace object_database_tool_test {

using test_support::RunCommand;

const std::string kTool = std::string(ROBOTD_BINARY_DIR) + "/tools/object_database/robotd-objects";
const std::string kPhotos = ROBOTD_OPENCV_DATA_DIR;

class ObjectDatabaseTool : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!std::filesystem::exists(kPhotos + "/box.png")) GTEST_SKIP() << "opencv-doc photos missing";
  }
  test_support::CommandResult Run(std::vector<std::string> args) {
    args.insert(args.begin(), kTool);
    return RunCommand(args, dir_.path());
  }
  test_support::TempDir dir_;
  std::string file_ = (dir_ / "objects.rdb").string();
};

TEST_F(ObjectDatabaseTool, AddsListsAndRemovesObjects) {
  auto added = Run({"add", file_, "box", kPhotos + "/box.png", "--max-features", "300"});
  ASSERT_EQ(added.exit_code, 0) << added.err;
  EXPECT_NE(added.out.find("added \"box\": 1 view(s)"), std::string::npos) << added.out;
  added =
      Run({"add", file_, "graf", kPhotos + "/graf1.png", kPhotos + "/graf3.png", "--box", "100,100,400,300"});
  ASSERT_EQ(added.exit_code, 0) << added.err;

  const auto listed = Run({"list", file_, "--json"});
  ASSERT_EQ(listed.exit_code, 0) << listed.err;
  const nlohmann::json list = nlohmann::json::parse(listed.out);
  EXPECT_EQ(list["detectors"], "D");
  EXPECT_EQ(list["max_features_per_detector"], 300);  // kept from the first add
  ASSERT_EQ(list["objects"].size(), 2u);
  EXPECT_EQ(list["objects"][0]["name"], "box");
  EXPECT_EQ(list["objects"][1]["name"], "graf");
  EXPECT_EQ(list["objects"][1]["views"].size(), 2u);
  EXPECT_LE(list["objects"][0]["features"].get<int>(), 300);
  EXPECT_GT(list["objects"][0]["features"].get<int>(), 50);

  // What the tool wrote is what the library reads.
  const auto database = perception::SiftObjectDatabase::Load(file_);
  EXPECT_EQ(database.ObjectNames(), (std::vector<std::string>{"box", "graf"}));

  const auto removed = Run({"remove", file_, "box"});
  ASSERT_EQ(removed.exit_code, 0) << removed.err;
  const auto text = Run({"list", file_});
  ASSERT_EQ(text.exit_code, 0) << text.err;
  EXPECT_NE(text.out.find("1 object(s)"), std::string::npos) << text.out;
  EXPECT_EQ(text.out.find("box"), std::string::npos) << text.out;
}

TEST_F(ObjectDatabaseTool, FailuresSayWhatAndLeaveTheFileUnchanged) {
  ASSERT_EQ(Run({"add", file_, "box", kPhotos + "/box.png"}).exit_code, 0);
  const std::string before = ReadWholeFile(file_);

  auto result = Run({"add", file_, "box", kPhotos + "/box.png"});
  EXPECT_EQ(result.exit_code, 1);
  EXPECT_NE(result.err.find("exists"), std::string::npos) << result.err;

  result = Run({"add", file_, "ghost", (dir_ / "no_such.png").string()});
  EXPECT_EQ(result.exit_code, 1);
  EXPECT_NE(result.err.find("no_such.png"), std::string::npos) << result.err;

  result = Run({"add", file_, "boxed", kPhotos + "/box.png", "--box", "1,2,three,4"});
  EXPECT_EQ(result.exit_code, 2);
  EXPECT_NE(result.err.find("--box"), std::string::npos) << result.err;

  result = Run({"remove", file_, "ghost"});
  EXPECT_EQ(result.exit_code, 1);
  EXPECT_NE(result.err.find("no object \"ghost\" (objects: box)"), std::string::npos) << result.err;

  EXPECT_EQ(Run({"frobnicate", file_}).exit_code, 2);
  EXPECT_EQ(ReadWholeFile(file_), before);

  std::string corrupt = before;
  corrupt[corrupt.size() / 2] ^= 0x33;
  WriteFileAtomically(dir_ / "corrupt.rdb", corrupt);
  result = Run({"list", (dir_ / "corrupt.rdb").string()});
  EXPECT_EQ(result.exit_code, 1);
  EXPECT_NE(result.err.find("corrupt.rdb"), std::string::npos) << result.err;
  result = Run({"add", (dir_ / "corrupt.rdb").string(), "x", kPhotos + "/box.png"});
  EXPECT_EQ(result.exit_code, 1);
  EXPECT_EQ(ReadWholeFile(dir_ / "corrupt.rdb"), corrupt);
}

}  // namespace object_database_tool_test
}  // namespace robotd
