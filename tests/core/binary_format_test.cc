#include "core/binary_format.h"

#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

namespace robotd {
namespace binary_format_test {

class BinaryFormatTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("robotd-binfmt-" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) + "-" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::filesystem::path dir_;
};

TEST_F(BinaryFormatTest, RoundTrips) {
  BinaryWriter writer;
  writer.Put<int32_t>(-7);
  writer.PutString("node-a");
  writer.PutVector(std::vector<float>{1.5f, 2.5f});
  WriteContainer(dir_ / "x.bin", "RBTDTEST", 3, writer.bytes());
  uint32_t version = 0;
  const std::string payload = ReadContainer(dir_ / "x.bin", "RBTDTEST", {2, 3}, &version);
  EXPECT_EQ(version, 3u);
  BinaryReader reader(payload, "x.bin");
  EXPECT_EQ(reader.Get<int32_t>(), -7);
  EXPECT_EQ(reader.GetString(), "node-a");
  EXPECT_EQ(reader.GetVector<float>(), (std::vector<float>{1.5f, 2.5f}));
  EXPECT_EQ(reader.remaining(), 0u);
  EXPECT_THROW(reader.Get<int32_t>(), FileError);
}

// Found by the fuzzers (fuzz/corpus/*/regression-empty-vector): an empty vector's data() is null,
// and copying zero bytes into it was undefined (UBSan: null passed to memcpy).
TEST_F(BinaryFormatTest, ReadsEmptyVectorsAndStrings) {
  BinaryWriter writer;
  writer.PutVector(std::vector<double>{});
  writer.PutString("");
  writer.PutVector(std::vector<uint32_t>{7});
  BinaryReader reader(writer.bytes(), "empty.bin");
  EXPECT_TRUE(reader.GetVector<double>().empty());
  EXPECT_EQ(reader.GetString(), "");
  EXPECT_EQ(reader.GetVector<uint32_t>(), (std::vector<uint32_t>{7}));
  std::vector<char> none;
  reader.GetBytes(none.data(), 0);
  EXPECT_EQ(reader.remaining(), 0u);
  EXPECT_THROW(reader.GetVector<uint32_t>(), FileError);
}

TEST_F(BinaryFormatTest, RejectsCorruptTruncatedAndForeignFiles) {
  WriteContainer(dir_ / "x.bin", "RBTDTEST", 1, std::string(100, 'a'));
  std::string bytes = ReadWholeFile(dir_ / "x.bin");
  auto write = [&](const std::string& name, const std::string& contents) {
    std::ofstream(dir_ / name, std::ios::binary) << contents;
    return dir_ / name;
  };
  std::string flipped = bytes;
  flipped[50] ^= 1;
  EXPECT_THROW(ReadContainer(write("flip.bin", flipped), "RBTDTEST", {1}), FileError);
  EXPECT_THROW(ReadContainer(write("short.bin", bytes.substr(0, 60)), "RBTDTEST", {1}), FileError);
  EXPECT_THROW(ReadContainer(write("tiny.bin", bytes.substr(0, 5)), "RBTDTEST", {1}), FileError);
  EXPECT_THROW(ReadContainer(dir_ / "x.bin", "RBTDOTHR", {1}), FileError);
  EXPECT_THROW(ReadContainer(dir_ / "x.bin", "RBTDTEST", {2}), FileError);
  try {
    ReadContainer(write("flip.bin", flipped), "RBTDTEST", {1});
  } catch (const FileError& e) {
    EXPECT_NE(std::string(e.what()).find("checksum"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("flip.bin"), std::string::npos);
  }
}

TEST_F(BinaryFormatTest, AtomicWriteLeavesNoTemporaryFiles) {
  WriteFileAtomically(dir_ / "a.txt", "one");
  WriteFileAtomically(dir_ / "a.txt", "two");
  EXPECT_EQ(ReadWholeFile(dir_ / "a.txt"), "two");
  int files = 0;
  for ([[maybe_unused]] const auto& entry : std::filesystem::directory_iterator(dir_)) ++files;
  EXPECT_EQ(files, 1);
  EXPECT_THROW(WriteFileAtomically(dir_ / "missing-dir" / "a.txt", "x"), FileError);
}

TEST_F(BinaryFormatTest, MappedContainerChecksLikeReadContainer) {
  WriteContainer(dir_ / "m.bin", "RBTDTEST", 2, "payload bytes");
  {
    MappedContainer mapped(dir_ / "m.bin", "RBTDTEST", {2});
    EXPECT_EQ(mapped.payload(), "payload bytes");
    EXPECT_EQ(mapped.version(), 2u);
  }
  std::string bytes = ReadWholeFile(dir_ / "m.bin");
  bytes.back() ^= 0x40;
  std::ofstream(dir_ / "bad.bin", std::ios::binary) << bytes;
  EXPECT_THROW(MappedContainer(dir_ / "bad.bin", "RBTDTEST", {2}), FileError);
  std::ofstream(dir_ / "cut.bin", std::ios::binary) << bytes.substr(0, 30);
  EXPECT_THROW(MappedContainer(dir_ / "cut.bin", "RBTDTEST", {2}), FileError);
  EXPECT_THROW(MappedContainer(dir_ / "m.bin", "RBTDOTHR", {2}), FileError);
  EXPECT_THROW(MappedContainer(dir_ / "m.bin", "RBTDTEST", {1}), FileError);
  EXPECT_THROW(MappedContainer(dir_ / "absent.bin", "RBTDTEST", {2}), FileError);
}

TEST(Crc32, KnownVector) { EXPECT_EQ(Crc32("123456789"), 0xCBF43926u); }

}  // namespace binary_format_test
}  // namespace robotd
