#include "perception/vocabulary_tree/vocabulary_tree.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <stdexcept>

#include "core/atomic_file.h"
#include "core/binary_format.h"
#include "perception/features/feature_options_file.h"
#include "perception/support/vt_synthetic_descriptors.h"
#include "perception/vocabulary_tree/vocabulary_tree_training.h"

namespace robotd::perception {
namespace {

// Root with children 1, 2; node 1 with children 3, 4. Every value of node n's centre is
// kValues[n].
VocabularyTree SmallTree() {
  constexpr uint8_t kValues[] = {0, 10, 100, 0, 20};
  std::vector<uint8_t> centers(5 * 128);
  for (int n = 0; n < 5; ++n) std::fill_n(centers.begin() + n * 128, 128, kValues[n]);
  return VocabularyTree::FromNodes({2, 2}, {1, 3, 0, 0, 0}, {2, 2, 0, 0, 0}, std::move(centers));
}

class VocabularyTreeFileTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("robotd-vtree-" + std::to_string(::getpid()) + "-" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::filesystem::path dir_;
};

TEST(VocabularyTree, DescendsToNearestChildAtEveryLevel) {
  const VocabularyTree tree = SmallTree();
  EXPECT_EQ(tree.node_count(), 5u);
  EXPECT_EQ(tree.leaf_count(), 3u);
  std::vector<float> descriptor(128, 4.0f);  // node 1 (10) before node 2 (100), then node 3 (0)
  EXPECT_EQ(tree.QuantizeToLeaf(descriptor.data()), 3u);
  std::fill(descriptor.begin(), descriptor.end(), 16.0f);
  EXPECT_EQ(tree.QuantizeToLeaf(descriptor.data()), 4u);
  // Aliasing of the hierarchy (Figure 6.8.b): 58 is nearer leaf 4 (20) than leaf 2 (100), but
  // at the first level node 2 (100) is nearer than node 1 (10), so descent ends in node 2.
  std::fill(descriptor.begin(), descriptor.end(), 58.0f);
  EXPECT_EQ(tree.QuantizeToLeaf(descriptor.data()), 2u);
  std::vector<uint8_t> bytes(128, 4);
  EXPECT_EQ(tree.QuantizeToLeaf(bytes.data()), 3u);
  EXPECT_EQ(tree.level(4), 2);
  EXPECT_EQ(tree.parent(4), 1u);
  std::vector<uint32_t> path;
  tree.AppendPath(4, path);
  EXPECT_EQ(path, (std::vector<uint32_t>{1, 4}));
}

TEST(VocabularyTree, QuantizesByteAndFloatMatricesAlike) {
  const VocabularyTree tree = SmallTree();
  cv::Mat bytes(3, 128, CV_8U);
  bytes.row(0).setTo(4);
  bytes.row(1).setTo(16);
  bytes.row(2).setTo(58);
  cv::Mat floats;
  bytes.convertTo(floats, CV_32F);
  EXPECT_EQ(tree.QuantizeToLeaves(bytes), (std::vector<uint32_t>{3, 4, 2}));
  EXPECT_EQ(tree.QuantizeToLeaves(floats), (std::vector<uint32_t>{3, 4, 2}));
  EXPECT_THROW(tree.QuantizeToLeaves(cv::Mat(2, 64, CV_32F, cv::Scalar(0))), std::invalid_argument);
}

TEST(VocabularyTree, RejectsInconsistentNodeArrays) {
  std::vector<uint8_t> centers(5 * 128, 0);
  // Children of node 1 listed before those of the root.
  EXPECT_THROW(VocabularyTree::FromNodes({2, 2}, {3, 1, 0, 0, 0}, {2, 2, 0, 0, 0}, centers),
               std::invalid_argument);
  // More children than the branch factor.
  EXPECT_THROW(VocabularyTree::FromNodes({2, 2}, {1, 0, 0, 0, 0}, {4, 0, 0, 0, 0}, centers),
               std::invalid_argument);
  // Deeper than the declared depth.
  EXPECT_THROW(VocabularyTree::FromNodes({2, 1}, {1, 3, 0, 0, 0}, {2, 2, 0, 0, 0}, centers),
               std::invalid_argument);
  // Centre array of the wrong size.
  EXPECT_THROW(VocabularyTree::FromNodes({2, 2}, {1, 3, 0, 0, 0}, {2, 2, 0, 0, 0}, std::vector<uint8_t>(128)),
               std::invalid_argument);
}

TEST_F(VocabularyTreeFileTest, RecordsTheDetectorCombination) {
  VocabularyTree tree = SmallTree();
  EXPECT_EQ(tree.detectors(), "");
  tree.set_detectors("DoG");
  EXPECT_EQ(tree.detectors(), "D");  // normalized
  tree.set_detectors("M+HE");
  tree.Write(dir_ / "tree.bin");
  EXPECT_EQ(VocabularyTree::Read(dir_ / "tree.bin").detectors(), "M+HE");
  EXPECT_THROW(tree.set_detectors("XYZ"), std::invalid_argument);
  tree.set_detectors("");
  tree.Write(dir_ / "unknown.bin");
  EXPECT_EQ(VocabularyTree::Read(dir_ / "unknown.bin").detectors(), "");
}

TEST_F(VocabularyTreeFileTest, RecordsTheFeatureOptionsItWasTrainedWith) {
  VocabularyTree tree = SmallTree();
  EXPECT_FALSE(tree.feature_options().has_value());
  tree.set_detectors("D");
  FeatureOptions options;
  options.dog.first_octave_scale = 1;
  options.dog.contrast_threshold = 0.03;
  options.max_features_per_detector = 400;
  tree.set_feature_options(options);
  tree.Write(dir_ / "tree.bin");
  const VocabularyTree loaded = VocabularyTree::Read(dir_ / "tree.bin");
  ASSERT_TRUE(loaded.feature_options().has_value());
  EXPECT_EQ(FeatureOptionsDifference(*loaded.feature_options(), options), "");
  EXPECT_EQ(loaded.fingerprint(), tree.fingerprint());  // not part of the fingerprint

  // Unknown options (a tree from descriptor files) stay unknown.
  tree.set_feature_options(std::nullopt);
  tree.Write(dir_ / "unknown.bin");
  EXPECT_FALSE(VocabularyTree::Read(dir_ / "unknown.bin").feature_options().has_value());

  FeatureOptions bad;
  bad.dog.first_octave_scale = 3;
  EXPECT_THROW(tree.set_feature_options(bad), std::invalid_argument);
}

// A format-2 file: the format-3 payload of a tree without recorded options, less the options
// flag, with the centre block realigned.
std::string Format2Payload(const std::filesystem::path& format3_file, const std::string& detectors) {
  uint32_t version = 0;
  std::string payload = ReadContainer(format3_file, "RBDVTREE", {3}, &version);
  const size_t flag_at = 4 + 4 + 1 + 4 + 8 + detectors.size();
  EXPECT_EQ(payload[flag_at], '\0');
  payload.erase(flag_at, 1);
  const size_t centre_bytes_at = flag_at + 8 * 2 + 5 * 4 + 5 * 2;  // the two node vectors
  const size_t old_offset = centre_bytes_at + 1 + 8;
  const size_t old_padding = (64 - old_offset % 64) % 64;
  const size_t new_padding = (64 - (old_offset - 1) % 64) % 64;
  const size_t padding_at = centre_bytes_at + 8;
  payload.erase(padding_at, old_padding);
  payload.insert(padding_at, std::string(new_padding, '\0'));
  return payload;
}

TEST_F(VocabularyTreeFileTest, AFormat2TreeReadsAsTrainedWithTheDoubledOctave) {
  VocabularyTree tree = SmallTree();
  tree.set_detectors("D");
  tree.Write(dir_ / "format3.bin");
  WriteContainer(dir_ / "format2.bin", "RBDVTREE", 2, Format2Payload(dir_ / "format3.bin", "D"));
  const VocabularyTree loaded = VocabularyTree::Read(dir_ / "format2.bin");
  EXPECT_EQ(loaded.detectors(), "D");
  EXPECT_EQ(loaded.fingerprint(), tree.fingerprint());
  ASSERT_TRUE(loaded.feature_options().has_value());
  FeatureOptions doubled;
  doubled.dog.first_octave_scale = 2;
  EXPECT_EQ(FeatureOptionsDifference(*loaded.feature_options(), doubled), "");
}

TEST(FeatureOptionsDifference, NamesTheFirstFieldThatDiffers) {
  FeatureOptions a, b;
  EXPECT_EQ(FeatureOptionsDifference(a, b), "");
  a.dog.first_octave_scale = 1;
  b.dog.first_octave_scale = 2;
  EXPECT_EQ(FeatureOptionsDifference(a, b), "dog.first_octave_scale: 1 against 2");
  b.mser.delta = 7;
  EXPECT_EQ(FeatureOptionsDifference(a, b), "mser.delta: 5 against 7");
}

TEST_F(VocabularyTreeFileTest, RoundTripsTrainedTree) {
  const cv::Mat centers = test_support::MakeHierarchicalCenters(5, 4, 20.0, 3);
  const auto data = test_support::SampleAllClusters(centers, 12, 6.0, 4);
  VocabularyTrainingOptions options;
  options.shape = {4, 3};
  options.num_threads = 1;
  for (CenterStorage storage : {CenterStorage::kUint8, CenterStorage::kFloat32}) {
    options.centers = storage;
    const VocabularyTree tree = TrainVocabularyTree(data.descriptors, options);
    tree.Write(dir_ / "tree.bin");
    const VocabularyTree loaded = VocabularyTree::Read(dir_ / "tree.bin");
    EXPECT_EQ(loaded.node_count(), tree.node_count());
    EXPECT_EQ(loaded.leaf_count(), tree.leaf_count());
    EXPECT_EQ(loaded.center_type(), tree.center_type());
    EXPECT_EQ(loaded.fingerprint(), tree.fingerprint());
    EXPECT_EQ(loaded.shape().branch_factor, 4);
    EXPECT_EQ(loaded.shape().depth, 3);
    EXPECT_EQ(loaded.QuantizeToLeaves(data.descriptors), tree.QuantizeToLeaves(data.descriptors));
    for (uint32_t node = 0; node < tree.node_count(); node += 7)
      EXPECT_EQ(loaded.Center(node), tree.Center(node));
  }
}

std::string ErrorOfReading(const std::filesystem::path& path) {
  try {
    VocabularyTree::Read(path);
  } catch (const FileError& error) {
    return error.what();
  }
  return "";
}

TEST_F(VocabularyTreeFileTest, ABadOptionsFlagOrOutOfRangeOptionsAreRefusedNamingTheFile) {
  VocabularyTree tree = SmallTree();
  tree.set_detectors("D");
  tree.set_feature_options(FeatureOptions{});
  tree.Write(dir_ / "good.bin");
  std::string payload = ReadContainer(dir_ / "good.bin", "RBDVTREE", {3});
  const size_t flag_at = 4 + 4 + 1 + 4 + 8 + 1;
  ASSERT_EQ(payload[flag_at], '\1');
  std::string bad_flag = payload;
  bad_flag[flag_at] = 7;
  WriteContainer(dir_ / "flag.bin", "RBDVTREE", 3, bad_flag);  // a valid checksum: the reader must look
  std::string error = ErrorOfReading(dir_ / "flag.bin");
  EXPECT_NE(error.find("bad feature-options flag 7"), std::string::npos) << error;
  EXPECT_NE(error.find("flag.bin"), std::string::npos) << error;
  // dog.octave_layers (the first stored field, int32) of 0 is out of range.
  std::string bad_options = payload;
  std::fill_n(bad_options.begin() + static_cast<std::ptrdiff_t>(flag_at + 1), 4, '\0');
  WriteContainer(dir_ / "options.bin", "RBDVTREE", 3, bad_options);
  error = ErrorOfReading(dir_ / "options.bin");
  EXPECT_NE(error.find("stored feature options: DogOptions.octave_layers"), std::string::npos) << error;
}

TEST_F(VocabularyTreeFileTest, RejectsTruncatedCorruptAndForeignFiles) {
  SmallTree().Write(dir_ / "tree.bin");
  const std::string bytes = ReadWholeFile(dir_ / "tree.bin");

  WriteFileAtomically(dir_ / "truncated.bin", bytes.substr(0, bytes.size() - 100));
  std::string error = ErrorOfReading(dir_ / "truncated.bin");
  EXPECT_NE(error.find("truncated.bin"), std::string::npos) << error;
  EXPECT_NE(error.find("truncated"), std::string::npos) << error;

  WriteFileAtomically(dir_ / "header_only.bin", bytes.substr(0, 10));
  EXPECT_NE(ErrorOfReading(dir_ / "header_only.bin").find("truncated"), std::string::npos);

  std::string corrupt = bytes;
  corrupt[corrupt.size() - 50] ^= 0x5A;
  WriteFileAtomically(dir_ / "corrupt.bin", corrupt);
  EXPECT_NE(ErrorOfReading(dir_ / "corrupt.bin").find("checksum"), std::string::npos);

  std::string foreign = bytes;
  foreign.replace(0, 8, "RBDMAP__");
  WriteFileAtomically(dir_ / "foreign.bin", foreign);
  EXPECT_NE(ErrorOfReading(dir_ / "foreign.bin").find("wrong magic"), std::string::npos);

  EXPECT_NE(ErrorOfReading(dir_ / "missing.bin").find("cannot open"), std::string::npos);
}

}  // namespace
}  // namespace robotd::perception
