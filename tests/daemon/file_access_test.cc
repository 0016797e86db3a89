// Which files clients may name: inside the data directory or daemon.file_dirs, after `..` and
// symlinks are resolved; relative paths are relative to the data directory; images over the
// size limit are refused before decoding.
#include "daemon/file_access.h"

#include <gtest/gtest.h>

#include <fstream>
#include <opencv2/imgcodecs.hpp>

#include "daemon/protocol.h"
#include "support/temp_dir.h"

namespace robotd {
namespace file_access_test {

class FileAccessTest : public ::testing::Test {
 protected:
  void SetUp() override {
    std::filesystem::create_directories(dir_ / "data");
    std::filesystem::create_directories(dir_ / "pictures");
    std::filesystem::create_directories(dir_ / "secret");
    options_.data_dir = dir_ / "data";
    options_.dirs = {dir_ / "pictures"};
    options_.max_image_bytes = 64 * 1024;
  }
  // The error code of `call`, "" when it does not throw.
  template <typename Call>
  std::string CodeOf(const Call& call) {
    try {
      call();
    } catch (const protocol::CommandError& error) {
      return error.code();
    }
    return "";
  }
  test_support::TempDir dir_;
  FileAccessOptions options_;
};

TEST_F(FileAccessTest, PathsInsideTheAllowedFoldersResolveAndOthersAreRefused) {
  const FileAccess files(options_);
  EXPECT_EQ(files.Resolve("map.png"), std::filesystem::weakly_canonical(dir_ / "data" / "map.png"));
  EXPECT_EQ(files.Resolve((dir_ / "pictures" / "a.png").string()),
            std::filesystem::weakly_canonical(dir_ / "pictures" / "a.png"));
  EXPECT_EQ(CodeOf([&] { files.Resolve((dir_ / "secret" / "a.png").string()); }), protocol::kNotAllowed);
  EXPECT_EQ(CodeOf([&] { files.Resolve("../secret/a.png"); }), protocol::kNotAllowed);
  EXPECT_EQ(CodeOf([&] { files.Resolve((dir_ / "pictures" / ".." / "secret" / "a.png").string()); }),
            protocol::kNotAllowed);
  // A folder whose name only starts like an allowed one is another folder.
  std::filesystem::create_directories(dir_ / "pictures2");
  EXPECT_EQ(CodeOf([&] { files.Resolve((dir_ / "pictures2" / "a.png").string()); }), protocol::kNotAllowed);
  EXPECT_EQ(CodeOf([&] { files.Resolve(""); }), protocol::kInvalidArgs);
  try {
    files.Resolve("/etc/passwd");
    FAIL() << "/etc/passwd was allowed";
  } catch (const protocol::CommandError& error) {
    EXPECT_NE(std::string(error.what()).find("daemon.file_dirs"), std::string::npos) << error.what();
  }
}

TEST_F(FileAccessTest, ASymlinkOutOfAnAllowedFolderIsFollowedAndRefused) {
  std::filesystem::create_directory_symlink(dir_ / "secret", dir_ / "pictures" / "link");
  std::ofstream(dir_ / "secret" / "key.png") << "x";
  const FileAccess files(options_);
  EXPECT_EQ(CodeOf([&] { files.Resolve((dir_ / "pictures" / "link" / "key.png").string()); }),
            protocol::kNotAllowed);
  EXPECT_EQ(CodeOf([&] { files.ReadImage((dir_ / "pictures" / "link" / "key.png").string()); }),
            protocol::kNotAllowed);
}

TEST_F(FileAccessTest, ImagesAreReadWithinTheLimits) {
  const FileAccess files(options_);
  cv::imwrite((dir_ / "data" / "small.png").string(), cv::Mat(40, 60, CV_8UC3, cv::Scalar(10, 20, 30)));
  const cv::Mat image = files.ReadImage("small.png");
  EXPECT_EQ(image.cols, 60);
  EXPECT_EQ(image.rows, 40);
  // Noise does not compress: a 200 x 200 PNG of it is far over 64 KiB.
  cv::Mat noise(200, 200, CV_8UC3);
  cv::randu(noise, 0, 255);
  cv::imwrite((dir_ / "data" / "big.png").string(), noise);
  EXPECT_EQ(CodeOf([&] { files.ReadImage("big.png"); }), protocol::kInvalidArgs);
  std::ofstream(dir_ / "data" / "text.png") << "not an image";
  EXPECT_EQ(CodeOf([&] { files.ReadImage("text.png"); }), protocol::kNotFound);
  EXPECT_EQ(CodeOf([&] { files.ReadImage("missing.png"); }), protocol::kNotFound);
}

TEST_F(FileAccessTest, OptionsAreChecked) {
  options_.dirs.push_back("relative/dir");
  EXPECT_THROW(FileAccess{options_}, std::invalid_argument);
  options_.dirs.pop_back();
  options_.max_image_bytes = 10;
  EXPECT_THROW(FileAccess{options_}, std::invalid_argument);
}

}  // namespace file_access_test
}  // namespace robotd
