// Corrupt, truncated and wrong-version data files (issue 17, "Bad input"): the map, the object
// database, the vocabulary tree and its database, and the selector table are each refused with
// the file's name and the reason; the daemon's stores carry on without them, and a map that did
// not load is never overwritten.
#include <gtest/gtest.h>

#include <cstring>
#include <opencv2/core/utility.hpp>
#include <random>

#include "core/atomic_file.h"
#include "daemon/map_store.h"
#include "daemon/recognition_models.h"
#include "perception/method_selection/method_selector.h"
#include "perception/sift_recognition/object_database.h"
#include "perception/vocabulary_tree/vocabulary_database.h"
#include "perception/vocabulary_tree/vocabulary_tree_training.h"
#include "support/object_models.h"
#include "support/random_descriptors.h"
#include "support/selector_samples.h"
#include "support/temp_dir.h"

namespace robotd {
namespace corrupt_data_files_test {

namespace fs = std::filesystem;

// The three damages of a container file, each with the words its error must contain.
struct Damage {
  const char* name;
  const char* reason;
  std::string (*apply)(std::string);
};
const std::vector<Damage>& Damages() {
  static const std::vector<Damage> damages = {
      {"truncated", "truncated", [](std::string b) { return b.substr(0, b.size() * 2 / 3); }},
      {"header-only", "truncated", [](std::string b) { return b.substr(0, 10); }},
      {"flipped", "checksum", [](std::string b) { b[b.size() - 3] ^= 0x20; return b; }},
      {"version", "unsupported format version 77", [](std::string b) {
         const uint32_t v = 77;
         std::memcpy(b.data() + 8, &v, 4);
         return b;
       }},
      {"foreign", "wrong magic", [](std::string b) { b[0] = 'X'; return b; }},
  };
  return damages;
}

class CorruptDataFiles : public ::testing::Test {
 protected:
  void SetUp() override { cv::setNumThreads(1); }
  // Replaces `file` by `damage` applied to `good`; returns the damaged bytes.
  std::string Damaged(const fs::path& file, const std::string& good, const Damage& damage) {
    const std::string bytes = damage.apply(good);
    WriteFileAtomically(file, bytes);
    return bytes;
  }
  test_support::TempDir dir_;
};

TEST_F(CorruptDataFiles, AMapThatDoesNotLoadIsNamedAndNeverOverwritten) {
  navigation::TopologicalMap map;
  navigation::MapNode node;
  node.name = "office";
  node.signature.descriptors = test_support::RandomUnitDescriptors(4, 1);
  node.signature.features.resize(4);
  map.AddNode(node);
  const fs::path path = dir_ / "map.rbtmap";
  map.Save(path);
  const std::string good = ReadWholeFile(path);
  for (const Damage& damage : Damages()) {
    // A sound header with a damaged or cut payload is salvaged record by record instead
    // (topological_map_test); the file is then kept aside before it is next written.
    if (std::string(damage.name) == "flipped" || std::string(damage.name) == "truncated") continue;
    SCOPED_TRACE(damage.name);
    const std::string bytes = Damaged(path, good, damage);
    MapStore store(path);
    store.Load();
    ASSERT_TRUE(store.load_error().has_value());
    EXPECT_NE(store.load_error()->find(path.string()), std::string::npos) << *store.load_error();
    EXPECT_NE(store.load_error()->find(damage.reason), std::string::npos) << *store.load_error();
    EXPECT_THROW(store.Modify([](navigation::TopologicalMap& m) { m.Remove("office"); }), MapUnavailable);
    EXPECT_EQ(ReadWholeFile(path), bytes);  // not replaced by an empty (or any) map
  }
}

TEST_F(CorruptDataFiles, ModelFilesAreNamedWithTheReasonAndRecognitionStartsWithout) {
  test_support::OnePosterDatabase().Save(dir_ / "objects.rdb");
  perception::VocabularyTrainingOptions training;
  training.shape = {3, 2};
  training.num_threads = 1;
  perception::VocabularyTree trained = perception::TrainVocabularyTree(test_support::RandomUnitDescriptors(60, 2), training);
  trained.set_detectors("D");
  trained.Write(dir_ / "objects.vt");
  auto tree = std::make_shared<const perception::VocabularyTree>(perception::VocabularyTree::Read(dir_ / "objects.vt"));
  perception::VocabularyDatabase database(tree);
  database.AddDocument(test_support::RandomUnitDescriptors(10, 3), "poster");
  database.Build();
  database.Write(dir_ / "objects.vtdb");
  RecognitionOptions options;
  options.policy = "both";
  ASSERT_TRUE(LoadRecognitionModels(options, dir_.path()).errors.empty());

  for (const char* file : {"objects.rdb", "objects.vt", "objects.vtdb"}) {
    const fs::path path = dir_ / file;
    const std::string good = ReadWholeFile(path);
    for (const Damage& damage : Damages()) {
      SCOPED_TRACE(std::string(file) + " " + damage.name);
      Damaged(path, good, damage);
      const RecognitionModels models = LoadRecognitionModels(options, dir_.path());
      ASSERT_EQ(models.errors.size(), 1u);
      EXPECT_NE(models.errors[0].find(path.string()), std::string::npos) << models.errors[0];
      EXPECT_NE(models.errors[0].find(damage.reason), std::string::npos) << models.errors[0];
      // The other method still loads: recognition runs without the broken file.
      EXPECT_EQ(models.Supports("sift"), std::string(file) != "objects.rdb");
      EXPECT_EQ(models.Supports("vt"), std::string(file) == "objects.rdb");
    }
    WriteFileAtomically(path, good);
  }
}

TEST_F(CorruptDataFiles, SelectorTableIsNamedWithTheReason) {
  const std::vector<perception::SelectorSample> samples = test_support::SeparableSelectorSamples(6, 1);
  perception::MethodSelectorOptions options;
  options.bins = 4;
  const fs::path path = dir_ / "selector.bin";
  perception::MethodSelector::Train(samples, options).Write(path);
  const std::string good = ReadWholeFile(path);
  for (const Damage& damage : Damages()) {
    SCOPED_TRACE(damage.name);
    Damaged(path, good, damage);
    try {
      (void)perception::MethodSelector::Read(path);
      ADD_FAILURE() << "a damaged table loaded";
    } catch (const FileError& error) {
      EXPECT_NE(std::string(error.what()).find(path.string()), std::string::npos) << error.what();
      EXPECT_NE(std::string(error.what()).find(damage.reason), std::string::npos) << error.what();
    }
  }
}

}  // namespace corrupt_data_files_test
}  // namespace robotd
