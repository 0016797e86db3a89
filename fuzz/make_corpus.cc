// Writes the valid seeds of the fuzzers of stored formats and device streams with the project's
// own writers (and a cut and a damaged variant of each), plus fuzz/data/tree.bin, the tree the
// vocabulary-database fuzzer reads. Usage: robotd-make-corpus <source dir>/fuzz
// A container seed is byte 0 (the version's index, as fuzz/fuzz_support.h SplitContainerInput
// reads it) followed by the file's payload.
#include <unistd.h>

#include <opencv2/imgproc.hpp>
#include <cstdio>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include "core/atomic_file.h"
#include "drivers/p2os/p2os_packet.h"
#include "navigation/topological_map.h"
#include "perception/evaluation/annotated_sequence.h"
#include "perception/method_selection/method_selector.h"
#include "perception/sift_recognition/object_database.h"
#include "perception/vocabulary_tree/vocabulary_database.h"
#include "perception/vocabulary_tree/vocabulary_tree_training.h"
#include "tests/support/random_descriptors.h"
#include "tests/support/selector_samples.h"

namespace fs = std::filesystem;
using namespace robotd;

namespace {

constexpr size_t kHeader = 24;  // container header: magic, version, size, CRC

fs::path root;

void Put(const std::string& fuzzer, const std::string& name, const std::string& bytes) {
  const fs::path dir = root / "corpus" / fuzzer;
  fs::create_directories(dir);
  WriteFileAtomically(dir / name, bytes);
}

// The container file at `path` as a seed of version index `index`, and its cut and flipped variants.
void PutContainer(const std::string& fuzzer, const std::string& name, const fs::path& path, char index) {
  const std::string file = ReadWholeFile(path);
  const std::string seed = std::string(1, index) + file.substr(kHeader);
  Put(fuzzer, name, seed);
  Put(fuzzer, name + "-cut", seed.substr(0, seed.size() * 2 / 3));
  std::string flipped = seed;
  flipped[flipped.size() / 2] ^= 0x5a;
  Put(fuzzer, name + "-flipped", flipped);
}

void MakeMap(const fs::path& scratch) {
  navigation::TopologicalMap map;
  for (int i = 0; i < 2; ++i) {
    navigation::MapNode node;
    node.name = i == 0 ? "office" : "office_door";
    node.signature.descriptors = robotd::test_support::RandomUnitDescriptors(3, i);
    for (int f = 0; f < 3; ++f) node.signature.features.push_back({0.5 * f - 1, 0.1 * f, 2.0f + f});
    node.signature.detectors = "D";
    node.signature.focal_length_px = 300;
    node.pose_hint = {1.0 * i, 0.5, 0.1};
    node.true_pose = node.pose_hint;
    node.SetSection(navigation::SectionTag("ALVH"), "home vector bytes");
    map.AddNode(node);
  }
  map.Link("office", "office_door", 2.5);
  map.Save(scratch / "map.bin");
  PutContainer("map", "two-nodes", scratch / "map.bin", 0);
  map.Save(scratch / "map-exact.bin", navigation::MapSaveOptions{false});
  PutContainer("map", "two-nodes-float", scratch / "map-exact.bin", 0);
  // The salvage path: the same payload with a broken container CRC (bit 7 of byte 0).
  const std::string file = ReadWholeFile(scratch / "map.bin");
  Put("map", "two-nodes-bad-crc", std::string(1, '\x80') + file.substr(kHeader));
  navigation::TopologicalMap().Save(scratch / "empty.bin");
  PutContainer("map", "empty", scratch / "empty.bin", 0);
}

void MakeObjects(const fs::path& scratch) {
  cv::Mat image(120, 160, CV_8U);
  cv::randu(image, 0, 255);
  cv::GaussianBlur(image, image, cv::Size(0, 0), 2);
  perception::SiftObjectDatabase database("D");
  database.AddObject("poster", {perception::ModelImage{image, {}, {}}});
  database.AddObject("box", {perception::ModelImage{image, {}, cv::Rect(20, 20, 80, 60)}});
  database.Save(scratch / "objects.bin");
  PutContainer("object_database", "two-objects-v3", scratch / "objects.bin", 2);
  perception::SiftObjectDatabase("D").Save(scratch / "none.bin");
  PutContainer("object_database", "empty-v3", scratch / "none.bin", 2);
}

void MakeVocabulary(const fs::path& scratch) {
  perception::VocabularyTrainingOptions options;
  options.shape = {3, 2};
  options.num_threads = 1;
  const cv::Mat training = robotd::test_support::RandomUnitDescriptors(60, 7);
  perception::VocabularyTree tree = perception::TrainVocabularyTree(training, options);
  tree.set_detectors("D");
  fs::create_directories(root / "data");
  perception::FeatureOptions features;
  features.dog.first_octave_scale = 1;
  tree.set_feature_options(features);  // format 3: the options block
  tree.Write(root / "data" / "tree.bin");
  PutContainer("vocabulary_tree", "3x2-v3", root / "data" / "tree.bin", 2);
  options.centers = perception::CenterStorage::kFloat32;
  perception::TrainVocabularyTree(training, options).Write(scratch / "float.bin");
  PutContainer("vocabulary_tree", "3x2-float-v3", scratch / "float.bin", 2);

  auto shared = std::make_shared<const perception::VocabularyTree>(perception::VocabularyTree::Read(root / "data" / "tree.bin"));
  perception::VocabularyDatabase database(shared);
  database.AddDocument(robotd::test_support::RandomUnitDescriptors(10, 8), "book");
  database.AddDocument(robotd::test_support::RandomUnitDescriptors(10, 9), "background");
  database.Build();
  database.Write(scratch / "database.bin");
  PutContainer("vocabulary_database", "two-documents", scratch / "database.bin", 0);
}

void MakeSelector(const fs::path& scratch) {
  const std::vector<perception::SelectorSample> samples = robotd::test_support::SeparableSelectorSamples(10, 3);
  perception::MethodSelectorOptions options;
  options.bins = 4;
  perception::MethodSelector::Train(samples, options).Write(scratch / "selector.bin");
  PutContainer("selector_table", "mse-4-bins", scratch / "selector.bin", 0);
}

void MakeSequence(const fs::path& scratch) {
  perception::AnnotatedSequence sequence;
  sequence.name = "hallway";
  sequence.objects.push_back({"poster", {"models/poster.png"}, "textured"});
  perception::AnnotatedFrame frame;
  frame.image = "frames/000001.png";
  frame.sequence = 1;
  frame.conditions.blurred = true;
  frame.objects.push_back({"poster", cv::Rect2d(10, 20, 30, 40), {false, true, false}, false});
  sequence.frames.push_back(frame);
  sequence.frames.push_back({"frames/000002.png", 2, {}, {}});
  perception::WriteAnnotatedSequence(scratch / "sequence.json", sequence);
  const std::string text = ReadWholeFile(scratch / "sequence.json");
  Put("annotated_sequence", "two-frames.json", text);
  Put("annotated_sequence", "two-frames-cut.json", text.substr(0, text.size() / 2));
}

// P2OS: framed commands and a standard SIP (ParseStandardSip's layout) with two sonars.
void MakeP2os() {
  using drivers::p2os::Bytes;
  Bytes stream;
  for (const Bytes& packet : {drivers::p2os::CommandPacket(drivers::p2os::kOpen),
                              drivers::p2os::CommandPacket(drivers::p2os::kVel, -300),
                              drivers::p2os::StringCommandPacket(drivers::p2os::kConfig, "p2at8+")}) {
    stream.insert(stream.end(), packet.begin(), packet.end());
  }
  Put("p2os_packet", "commands", std::string(1, '\x40') + std::string(stream.begin(), stream.end()));
  Bytes sip = {0x32, 0x10, 0x00, 0x20, 0x00, 0x00, 0x04, 0x64, 0x00, 0x60, 0x00, 120, 0x01, 0x00,
               0x00, 0x00, 0x01, 0x00, 45,   2,    0,    0x10, 0x01, 1,    0x20, 0x02, 0x00, 0x00,
               0x11, 0x00, 0x00, 0x2c, 0x01, 0x01, 0x64, 0x00};
  const Bytes framed = drivers::p2os::Frame(sip);
  Bytes two = framed;
  two.insert(two.end(), 5, 0xFA);  // noise between packets
  two.insert(two.end(), framed.begin(), framed.end());
  Put("p2os_packet", "two-sips", std::string(1, '\x60') + std::string(two.begin(), two.end()));
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: robotd-make-corpus <source dir>/fuzz\n");
    return 2;
  }
  root = argv[1];
  const fs::path scratch = fs::temp_directory_path() / ("robotd-make-corpus-" + std::to_string(getpid()));
  fs::create_directories(scratch);
  MakeMap(scratch);
  MakeObjects(scratch);
  MakeVocabulary(scratch);
  MakeSelector(scratch);
  MakeSequence(scratch);
  MakeP2os();
  fs::remove_all(scratch);
  return 0;
}
