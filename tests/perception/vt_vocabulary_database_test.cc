#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <random>
#include <stdexcept>

#include "core/atomic_file.h"
#include "perception/support/vt_synthetic_descriptors.h"
#include "perception/vocabulary_tree/vocabulary_database.h"
#include "perception/vocabulary_tree/vocabulary_tree_training.h"
#include "support/error_of.h"

namespace robotd::perception {
namespace {

// A 4 x 3 tree over 48 clusters and documents that each mix descriptors of a few clusters.
class VocabularyDatabaseTest : public ::testing::TestWithParam<VocabularyDatabaseOptions> {
 protected:
  static void SetUpTestSuite() {
    centers_ = new cv::Mat(test_support::MakeHierarchicalCenters(12, 4, 15.0, 101));
    const auto data = test_support::SampleAllClusters(*centers_, 15, 6.0, 102);
    VocabularyTrainingOptions options;
    options.shape = {4, 3};
    options.num_threads = 1;
    tree_ = new std::shared_ptr<const VocabularyTree>(
        std::make_shared<VocabularyTree>(TrainVocabularyTree(data.descriptors, options)));
  }
  static void TearDownTestSuite() {
    delete centers_;
    delete tree_;
  }

  // Document d draws 40 descriptors from 4 clusters picked by its own generator.
  static cv::Mat DocumentDescriptors(int d, double noise = 6.0) {
    std::mt19937_64 rng(1000 + d);
    std::vector<cv::Mat> blocks;
    for (int i = 0; i < 4; ++i) {
      const int cluster = static_cast<int>(rng() % centers_->rows);
      blocks.push_back(test_support::SampleAround(*centers_, cluster, 10, noise, rng));
    }
    cv::Mat all;
    cv::vconcat(blocks, all);
    return all;
  }

  VocabularyDatabase MakeDatabase(int documents) const {
    VocabularyDatabase database(*tree_, GetParam());
    for (int d = 0; d < documents; ++d)
      database.AddDocument(DocumentDescriptors(d), "class" + std::to_string(d % 5));
    database.Build();
    return database;
  }

  static cv::Mat* centers_;
  static std::shared_ptr<const VocabularyTree>* tree_;
};
cv::Mat* VocabularyDatabaseTest::centers_ = nullptr;
std::shared_ptr<const VocabularyTree>* VocabularyDatabaseTest::tree_ = nullptr;

TEST_P(VocabularyDatabaseTest, DocumentScoresItselfBest) {
  const VocabularyDatabase database = MakeDatabase(30);
  for (int d = 0; d < 30; ++d) {
    const auto results = database.Query(DocumentDescriptors(d), 3);
    ASSERT_FALSE(results.empty());
    EXPECT_EQ(results[0].document, static_cast<uint32_t>(d));
    // Exact for float signatures; uint8 rounding leaves a small residue.
    EXPECT_NEAR(results[0].distance, 0.0, GetParam().storage == SignatureStorage::kUint8 ? 0.05 : 1e-6);
    if (results.size() > 1) {
      EXPECT_GT(results[1].distance, results[0].distance);
    }
  }
}

TEST_P(VocabularyDatabaseTest, InvertedFilesEqualBruteForce) {
  const VocabularyDatabase database = MakeDatabase(40);
  for (int q = 0; q < 20; ++q) {
    // Noisier re-draws of documents and unrelated mixtures.
    const cv::Mat query = DocumentDescriptors(q < 10 ? q : 500 + q, 12.0);
    const WordHistogram histogram = database.CountWords(query);
    const auto inverted = database.Query(histogram, 1000, ScoringMethod::kInvertedFiles);
    const auto brute = database.Query(histogram, 1000, ScoringMethod::kBruteForce);
    ASSERT_EQ(inverted.size(), brute.size()) << "query " << q;
    ASSERT_FALSE(inverted.empty());
    for (size_t i = 0; i < inverted.size(); ++i) {
      EXPECT_EQ(inverted[i].document, brute[i].document) << "query " << q << " rank " << i;
      // The two sums take their terms in another order; that is the only difference.
      EXPECT_NEAR(inverted[i].distance, brute[i].distance, 1e-12) << "query " << q << " rank " << i;
    }
    const auto top3 = database.Query(histogram, 3, ScoringMethod::kInvertedFiles);
    ASSERT_EQ(top3.size(), 3u);
    for (size_t i = 0; i < 3; ++i) EXPECT_EQ(top3[i].document, inverted[i].document);
  }
}

TEST_P(VocabularyDatabaseTest, RoundTripsThroughFileAndRefusesOtherTree) {
  const VocabularyDatabase database = MakeDatabase(12);
  const auto dir = std::filesystem::temp_directory_path() / ("robotd-vtdb-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  database.Write(dir / "db.bin");
  const VocabularyDatabase loaded = VocabularyDatabase::Read(dir / "db.bin", *tree_);
  EXPECT_EQ(loaded.document_count(), 12u);
  EXPECT_EQ(loaded.classes(), database.classes());
  EXPECT_EQ(loaded.options().norm, GetParam().norm);
  for (int q = 0; q < 12; ++q) {
    const auto a = database.Query(DocumentDescriptors(q, 10.0), 5);
    const auto b = loaded.Query(DocumentDescriptors(q, 10.0), 5);
    ASSERT_EQ(a.size(), b.size());
    for (size_t i = 0; i < a.size(); ++i) {
      EXPECT_EQ(a[i].document, b[i].document);
      EXPECT_EQ(a[i].distance, b[i].distance);
    }
  }
  // Another tree (different centres) is refused by name.
  std::vector<uint8_t> centers(3 * 128, 7);
  auto other =
      std::make_shared<VocabularyTree>(VocabularyTree::FromNodes({2, 1}, {1, 0, 0}, {2, 0, 0}, centers));
  EXPECT_THAT(test_support::ErrorOf<FileError>([&] { VocabularyDatabase::Read(dir / "db.bin", other); }),
              ::testing::HasSubstr("another vocabulary tree"));
  std::string bytes = ReadWholeFile(dir / "db.bin");
  bytes[bytes.size() / 2] ^= 0x11;
  WriteFileAtomically(dir / "corrupt.bin", bytes);
  EXPECT_THROW(VocabularyDatabase::Read(dir / "corrupt.bin", *tree_), FileError);
  std::filesystem::remove_all(dir);
}

INSTANTIATE_TEST_SUITE_P(
    SignatureVariants, VocabularyDatabaseTest,
    ::testing::Values(
        VocabularyDatabaseOptions{SignatureWords::kAllNodes, SignatureNorm::kL1, SignatureStorage::kFloat32},
        VocabularyDatabaseOptions{SignatureWords::kAllNodes, SignatureNorm::kL2, SignatureStorage::kFloat32},
        VocabularyDatabaseOptions{SignatureWords::kLeaves, SignatureNorm::kL1, SignatureStorage::kFloat32},
        VocabularyDatabaseOptions{SignatureWords::kLeaves, SignatureNorm::kL2, SignatureStorage::kFloat32},
        VocabularyDatabaseOptions{SignatureWords::kAllNodes, SignatureNorm::kL1, SignatureStorage::kUint8},
        VocabularyDatabaseOptions{SignatureWords::kAllNodes, SignatureNorm::kL2, SignatureStorage::kUint8}));

// Root with leaves 1, 2, 3.
std::shared_ptr<const VocabularyTree> ThreeLeafTree() {
  std::vector<uint8_t> centers(4 * 128, 0);
  return std::make_shared<VocabularyTree>(
      VocabularyTree::FromNodes({3, 1}, {1, 0, 0, 0}, {3, 0, 0, 0}, centers));
}

TEST(VocabularyDatabaseWeights, FollowEntropyOfDocumentFrequency) {
  VocabularyDatabase database(ThreeLeafTree(),
                              {SignatureWords::kLeaves, SignatureNorm::kL1, SignatureStorage::kFloat32});
  database.AddDocument(WordHistogram{{1, 2}, {2, 1}}, "a");
  database.AddDocument(WordHistogram{{1, 1}}, "b");
  database.AddDocument(WordHistogram{{1, 5}}, "b");
  database.AddDocument(WordHistogram{{1, 1}, {2, 3}}, "c");
  database.Build();
  EXPECT_DOUBLE_EQ(database.weight(1), 0.0);            // in every document: no information
  EXPECT_DOUBLE_EQ(database.weight(2), std::log(2.0));  // eq. 6.2: ln(4 / 2)
  EXPECT_DOUBLE_EQ(database.weight(3), 0.0);            // in none
  EXPECT_EQ(database.classes(), (std::vector<std::string>{"a", "b", "c"}));
  EXPECT_EQ(database.label_of(2), "b");
  // Only word 2 is informative, so a query with it matches documents 0 and 3 at distance 0.
  const auto results = database.Query(WordHistogram{{1, 4}, {2, 1}}, 10);
  ASSERT_EQ(results.size(), 2u);
  EXPECT_EQ(results[0].document, 0u);
  EXPECT_EQ(results[1].document, 3u);
  EXPECT_NEAR(results[0].distance, 0.0, 1e-12);
  // A query of uninformative words has no signature at all.
  EXPECT_TRUE(database.Query(WordHistogram{{1, 3}}, 10).empty());
}

TEST(VocabularyDatabaseWeights, AllNodeWordsIncludeEveryPathNode) {
  std::vector<uint8_t> centers(5 * 128, 0);
  auto tree = std::make_shared<VocabularyTree>(
      VocabularyTree::FromNodes({2, 2}, {1, 3, 0, 0, 0}, {2, 2, 0, 0, 0}, centers));
  VocabularyDatabase all_nodes(tree,
                               {SignatureWords::kAllNodes, SignatureNorm::kL1, SignatureStorage::kFloat32});
  const std::vector<uint32_t> leaves{3, 4, 4, 2};
  EXPECT_EQ(all_nodes.CountWordsOfLeaves(leaves), (WordHistogram{{1, 3}, {2, 1}, {3, 1}, {4, 2}}));
  VocabularyDatabase leaves_only(tree,
                                 {SignatureWords::kLeaves, SignatureNorm::kL1, SignatureStorage::kFloat32});
  EXPECT_EQ(leaves_only.CountWordsOfLeaves(leaves), (WordHistogram{{2, 1}, {3, 1}, {4, 2}}));
}

TEST(VocabularyDatabaseWeights, RejectsBadInput) {
  VocabularyDatabase database(ThreeLeafTree());
  EXPECT_THROW(database.AddDocument(WordHistogram{{9, 1}}, "x"), std::invalid_argument);
  EXPECT_THROW(database.AddDocument(WordHistogram{{2, 1}, {1, 1}}, "x"), std::invalid_argument);
  database.AddDocument(WordHistogram{{1, 1}}, "x");
  EXPECT_THROW(database.Query(WordHistogram{{1, 1}}, 3), std::logic_error);
  EXPECT_THROW(VocabularyDatabase(nullptr), std::invalid_argument);
}

TEST(VocabularyDatabaseWeights, ByteSignaturesTakeLessMemory) {
  auto tree = ThreeLeafTree();
  VocabularyDatabase floats(tree, {SignatureWords::kLeaves, SignatureNorm::kL1, SignatureStorage::kFloat32});
  VocabularyDatabase bytes(tree, {SignatureWords::kLeaves, SignatureNorm::kL1, SignatureStorage::kUint8});
  for (uint32_t d = 0; d < 200; ++d) {
    const WordHistogram histogram{{1, 1 + d % 3}, {2, 1 + d % 5}, {3, 1 + d % 7}};
    floats.AddDocument(histogram, "c");
    bytes.AddDocument(histogram, "c");
  }
  floats.AddDocument(WordHistogram{{1, 1}}, "d");  // so that no word is in every document
  bytes.AddDocument(WordHistogram{{1, 1}}, "d");
  floats.Build();
  bytes.Build();
  EXPECT_LT(bytes.memory().inverted_files_bytes, floats.memory().inverted_files_bytes);
  EXPECT_LT(bytes.memory().signatures_bytes, floats.memory().signatures_bytes);
}

}  // namespace
}  // namespace robotd::perception
