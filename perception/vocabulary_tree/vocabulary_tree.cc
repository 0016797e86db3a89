#include "perception/vocabulary_tree/vocabulary_tree.h"

#include <algorithm>
#include <cassert>
#include <limits>
#include <stdexcept>

#include "core/binary_format.h"
#include "perception/features/detect_features.h"
#include "perception/features/feature_options_file.h"
#include "perception/vocabulary_tree/internal/descriptor_distance.h"

namespace robotd::perception {

namespace {

constexpr char kTreeMagic[] = "RBDVTREE";
// 1: shape, nodes, centres; 2: also the detector combination the tree was trained on; 3: also the
// feature options (perception/features/feature_options_file.h), when known.
constexpr uint32_t kTreeFormatVersion = 3;
constexpr size_t kCenterAlignment = 64;

void CheckShape(TreeShape shape) {
  if (shape.branch_factor < 2 || shape.branch_factor > std::numeric_limits<uint16_t>::max()) {
    throw std::invalid_argument("vocabulary tree: branch_factor must be in [2, 65535] (got " +
                                std::to_string(shape.branch_factor) + ")");
  }
  if (shape.depth < 1 || shape.depth > 64) {
    throw std::invalid_argument("vocabulary tree: depth must be in [1, 64] (got " +
                                std::to_string(shape.depth) + ")");
  }
}

}  // namespace

VocabularyTree::VocabularyTree() : first_child_(1, 0), child_count_(1, 0) {
  OwnCenters(std::string(kDescriptorLength, '\0'));
  Index();
}

void VocabularyTree::OwnCenters(std::string bytes) {
  auto owner = std::make_shared<const std::string>(std::move(bytes));
  center_data_ = owner->data();
  center_bytes_ = owner->size();
  center_owner_ = std::move(owner);
}

VocabularyTree VocabularyTree::FromNodeBytes(TreeShape shape, std::vector<uint32_t> first_child,
                                             std::vector<uint16_t> child_count, CenterType center_type,
                                             std::string center_bytes) {
  CheckShape(shape);
  VocabularyTree tree;
  tree.shape_ = shape;
  tree.center_type_ = center_type;
  tree.first_child_ = std::move(first_child);
  tree.child_count_ = std::move(child_count);
  tree.OwnCenters(std::move(center_bytes));
  tree.Index();
  return tree;
}

VocabularyTree VocabularyTree::FromNodes(TreeShape shape, std::vector<uint32_t> first_child,
                                         std::vector<uint16_t> child_count, std::vector<uint8_t> centers) {
  return FromNodeBytes(shape, std::move(first_child), std::move(child_count), CenterType::kUint8,
                       std::string(reinterpret_cast<const char*>(centers.data()), centers.size()));
}

VocabularyTree VocabularyTree::FromNodes(TreeShape shape, std::vector<uint32_t> first_child,
                                         std::vector<uint16_t> child_count, std::vector<float> centers) {
  return FromNodeBytes(
      shape, std::move(first_child), std::move(child_count), CenterType::kFloat32,
      std::string(reinterpret_cast<const char*>(centers.data()), centers.size() * sizeof(float)));
}

void VocabularyTree::Index(bool compute_fingerprint) {
  const size_t nodes = child_count_.size();
  auto fail = [](const std::string& what) { throw std::invalid_argument("vocabulary tree: " + what); };
  if (nodes == 0) fail("no root node");
  if (first_child_.size() != nodes) fail("first_child and child_count differ in length");
  if (nodes > std::numeric_limits<uint32_t>::max()) fail("more than 2^32 nodes");
  const size_t value_size = center_type_ == CenterType::kUint8 ? 1 : sizeof(float);
  if (center_bytes_ != nodes * kDescriptorLength * value_size) {
    fail("centre array holds " + std::to_string(center_bytes_ / value_size) + " values, expected " +
         std::to_string(nodes * kDescriptorLength));
  }
  parent_.assign(nodes, kRoot);
  level_.assign(nodes, 0);
  leaf_count_ = 0;
  // Breadth-first numbering: the children of the internal nodes, taken in id order, are the
  // ids 1, 2, ... in sequence. This single pass proves every node but the root has exactly one
  // parent with a smaller id, so descent always terminates.
  size_t next = 1;
  for (size_t n = 0; n < nodes; ++n) {
    const uint32_t count = child_count_[n];
    if (count == 0) {
      first_child_[n] = 0;
      ++leaf_count_;
      continue;
    }
    if (count > static_cast<uint32_t>(shape_.branch_factor)) {
      fail("node " + std::to_string(n) + " has " + std::to_string(count) + " children, branch factor is " +
           std::to_string(shape_.branch_factor));
    }
    if (first_child_[n] != next || next <= n) {
      fail("node " + std::to_string(n) + " children are not in breadth-first order");
    }
    if (next + count > nodes) fail("node " + std::to_string(n) + " children run past the node array");
    for (uint32_t c = 0; c < count; ++c) {
      parent_[next + c] = static_cast<uint32_t>(n);
      level_[next + c] = static_cast<uint8_t>(level_[n] + 1);
      if (level_[next + c] > shape_.depth) {
        fail("node " + std::to_string(next + c) + " is deeper than the tree depth " +
             std::to_string(shape_.depth));
      }
    }
    next += count;
  }
  if (next != nodes) fail(std::to_string(nodes - next) + " nodes have no parent");
  // Structure plus centres identify the tree; computed only when built in memory (Read takes
  // the stored value, which the container CRC already covers, to keep loading fast).
  if (!compute_fingerprint) return;
  const std::string_view structure(reinterpret_cast<const char*>(child_count_.data()),
                                   child_count_.size() * sizeof(uint16_t));
  const std::string_view centers(center_data_, center_bytes_);
  fingerprint_ = (Crc32(structure) * 0x9E3779B1u) ^ Crc32(centers);
}

template <typename Query>
uint32_t VocabularyTree::Descend(const Query* descriptor) const {
  uint32_t node = kRoot;
  while (child_count_[node] != 0) {
    const uint32_t begin = first_child_[node];
    const uint32_t end = begin + child_count_[node];
    uint32_t best = begin;
    float best_distance = std::numeric_limits<float>::infinity();
    for (uint32_t child = begin; child < end; ++child) {
      const float distance =
          center_type_ == CenterType::kUint8
              ? internal::SquaredDistance128(descriptor, centers_u8() + size_t{child} * kDescriptorLength)
              : internal::SquaredDistance128(descriptor, centers_f32() + size_t{child} * kDescriptorLength);
      if (distance < best_distance) {
        best_distance = distance;
        best = child;
      }
    }
    node = best;
  }
  return node;
}

uint32_t VocabularyTree::QuantizeToLeaf(const float* descriptor) const { return Descend(descriptor); }
uint32_t VocabularyTree::QuantizeToLeaf(const uint8_t* descriptor) const { return Descend(descriptor); }

std::vector<uint32_t> VocabularyTree::QuantizeToLeaves(const cv::Mat& descriptors) const {
  if (descriptors.empty()) return {};
  if (descriptors.cols != kDescriptorLength || descriptors.channels() != 1 ||
      (descriptors.depth() != CV_8U && descriptors.depth() != CV_32F)) {
    throw std::invalid_argument(
        "VocabularyTree::QuantizeToLeaves: descriptors must be N x 128 CV_8U or CV_32F (got " +
        std::to_string(descriptors.rows) + " x " + std::to_string(descriptors.cols) + ", type " +
        std::to_string(descriptors.type()) + ")");
  }
  std::vector<uint32_t> leaves(descriptors.rows);
  for (int r = 0; r < descriptors.rows; ++r) {
    leaves[r] = descriptors.depth() == CV_8U ? Descend(descriptors.ptr<uint8_t>(r))
                                             : Descend(descriptors.ptr<float>(r));
  }
  return leaves;
}

void VocabularyTree::AppendPath(uint32_t node, std::vector<uint32_t>& path) const {
  assert(node < node_count());
  const size_t start = path.size();
  for (uint32_t n = node; n != kRoot; n = parent_[n]) path.push_back(n);
  std::reverse(path.begin() + static_cast<std::ptrdiff_t>(start), path.end());
}

std::vector<float> VocabularyTree::Center(uint32_t node) const {
  assert(node < node_count());
  std::vector<float> center(kDescriptorLength);
  for (int j = 0; j < kDescriptorLength; ++j) {
    const size_t at = size_t{node} * kDescriptorLength + j;
    center[j] = center_type_ == CenterType::kUint8 ? centers_u8()[at] : centers_f32()[at];
  }
  return center;
}

size_t VocabularyTree::MemoryBytes() const {
  return center_bytes_ + node_count() * (sizeof(uint32_t) * 2 + sizeof(uint16_t) + sizeof(uint8_t));
}

void VocabularyTree::set_detectors(const std::string& detectors) {
  detectors_ =
      detectors.empty() ? std::string() : FormatDetectorCombination(ParseDetectorCombination(detectors));
}

void VocabularyTree::set_feature_options(std::optional<FeatureOptions> options) {
  if (options) options->Check();
  feature_options_ = std::move(options);
}

void VocabularyTree::Write(const std::filesystem::path& path) const {
  BinaryWriter writer;
  writer.Put<uint32_t>(static_cast<uint32_t>(shape_.branch_factor));
  writer.Put<uint32_t>(static_cast<uint32_t>(shape_.depth));
  writer.Put<uint8_t>(static_cast<uint8_t>(center_type_));
  writer.Put<uint32_t>(fingerprint_);
  writer.PutString(detectors_);
  writer.Put<uint8_t>(feature_options_.has_value() ? 1 : 0);  // format 3 onwards
  if (feature_options_) WriteFeatureOptions(writer, *feature_options_);
  writer.PutVector(first_child_);
  writer.PutVector(child_count_);
  // Centres last, 64-byte aligned within the payload, so Read can use them in place.
  writer.Put<uint64_t>(center_bytes_);
  const size_t padding = (kCenterAlignment - writer.bytes().size() % kCenterAlignment) % kCenterAlignment;
  const char zeros[kCenterAlignment] = {};
  writer.PutBytes(zeros, padding);
  writer.PutBytes(center_data_, center_bytes_);
  WriteContainer(path, std::string_view(kTreeMagic, 8), kTreeFormatVersion, writer.bytes());
}

VocabularyTree VocabularyTree::Read(const std::filesystem::path& path) {
  auto file = std::make_shared<const MappedContainer>(path, std::string_view(kTreeMagic, 8),
                                                      std::vector<uint32_t>{1, 2, kTreeFormatVersion});
  const std::string_view payload = file->payload();
  BinaryReader reader(payload, path.string());
  TreeShape shape;
  shape.branch_factor = static_cast<int>(reader.Get<uint32_t>());
  shape.depth = static_cast<int>(reader.Get<uint32_t>());
  const auto center_type = static_cast<CenterType>(reader.Get<uint8_t>());
  const uint32_t fingerprint = reader.Get<uint32_t>();
  std::string detectors;
  if (file->version() >= 2) {
    detectors = reader.GetString();
    try {
      if (!detectors.empty()) detectors = FormatDetectorCombination(ParseDetectorCombination(detectors));
    } catch (const std::invalid_argument& error) {
      reader.Fail(std::string("bad detector combination: ") + error.what());
    }
  }
  std::optional<FeatureOptions> feature_options;
  if (file->version() >= 3) {
    const uint8_t recorded = reader.Get<uint8_t>();
    if (recorded > 1) reader.Fail("bad feature-options flag " + std::to_string(recorded));
    if (recorded == 1) feature_options = ReadFeatureOptions(reader, /*with_first_octave_scale=*/true);
  } else if (!detectors.empty()) {
    // Format 2 trees were trained on images with the default options of then.
    feature_options = FeatureOptionsBeforeFirstOctaveWasStored();
  }
  std::vector<uint32_t> first_child = reader.GetVector<uint32_t>();
  std::vector<uint16_t> child_count = reader.GetVector<uint16_t>();
  const uint64_t center_bytes = reader.Get<uint64_t>();
  const size_t offset = payload.size() - reader.remaining();
  const size_t padding = (kCenterAlignment - offset % kCenterAlignment) % kCenterAlignment;
  if (reader.remaining() < padding || reader.remaining() - padding != center_bytes) {
    reader.Fail("centre block of " + std::to_string(center_bytes) +
                " bytes does not fill the rest of the file");
  }
  if (center_type != CenterType::kUint8 && center_type != CenterType::kFloat32) {
    reader.Fail("unknown centre type " + std::to_string(static_cast<int>(center_type)));
  }
  VocabularyTree tree;
  try {
    CheckShape(shape);
    tree.shape_ = shape;
    tree.first_child_ = std::move(first_child);
    tree.child_count_ = std::move(child_count);
    tree.center_type_ = center_type;
    tree.center_data_ = payload.data() + offset + padding;
    tree.center_bytes_ = center_bytes;
    tree.center_owner_ = std::move(file);
    tree.Index(/*compute_fingerprint=*/false);
  } catch (const std::invalid_argument& error) {
    throw FileError(path.string() + ": inconsistent vocabulary tree: " + error.what());
  }
  tree.fingerprint_ = fingerprint;
  tree.detectors_ = std::move(detectors);
  tree.feature_options_ = std::move(feature_options);
  return tree;
}

}  // namespace robotd::perception
