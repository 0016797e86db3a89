#pragma once
// The vocabulary tree of Nister and Stewenius (thesis ch. 6): a hierarchy of cluster centres of
// 128-D descriptors with branch factor k and depth L. A descriptor is quantized by descending
// from the root, at each level moving to the nearest of at most k child centres, so the look-up
// costs k * L comparisons instead of k^L (Figure 6.8.a). Every node is a visual word; the leaves
// are the finest ones.
//
// The tree is only the quantizer: node weights and documents live in VocabularyDatabase, so one
// tree serves object recognition and the re-ranking of map nodes alike.
#include <cstdint>
#include <filesystem>
#include <memory>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "perception/features/feature_options.h"

namespace robotd::perception {

// Branch factor k and depth L; thesis 6.2 uses k=10, L=4 for tuning and k=9, L=4 as the
// selected configuration; Table 6.4 spans 2^12 to 4096^1.
struct TreeShape {
  int branch_factor = 10;  // children per node (k), >= 2
  int depth = 4;           // levels below the root (L), >= 1
};

// How the centres are stored. SIFT descriptors (OpenCV's float ones included) take integer
// values in [0, 255], so uint8 centres lose nothing useful and make a tree 4x smaller.
enum class CenterType : uint8_t { kUint8 = 1, kFloat32 = 2 };

class VocabularyTree {
 public:
  static constexpr int kDescriptorLength = 128;
  static constexpr uint32_t kRoot = 0;

  // An empty tree (only a root, no words); assign a trained or loaded one.
  VocabularyTree();

  // Assembles a tree from its arrays (training and loading use this). Nodes are numbered in
  // breadth-first order with the root as node 0; the children of node n are the contiguous ids
  // first_child[n] .. first_child[n] + child_count[n] - 1 (child_count 0 marks a leaf). Centres
  // are node_count x 128 values in node order (the root's row is unused). Throws
  // std::invalid_argument naming the inconsistency.
  static VocabularyTree FromNodes(TreeShape shape, std::vector<uint32_t> first_child,
                                  std::vector<uint16_t> child_count, std::vector<uint8_t> centers);
  static VocabularyTree FromNodes(TreeShape shape, std::vector<uint32_t> first_child,
                                  std::vector<uint16_t> child_count, std::vector<float> centers);

  // The leaf reached by greedy descent (thesis ch. 6). `descriptor` holds 128 values.
  uint32_t QuantizeToLeaf(const float* descriptor) const;
  uint32_t QuantizeToLeaf(const uint8_t* descriptor) const;
  // The leaf of every row of an N x 128 CV_8U or CV_32F matrix; throws std::invalid_argument
  // for any other shape or type.
  std::vector<uint32_t> QuantizeToLeaves(const cv::Mat& descriptors) const;
  // Appends the nodes on the path from level 1 down to `node` (root excluded), top first.
  void AppendPath(uint32_t node, std::vector<uint32_t>& path) const;

  TreeShape shape() const { return shape_; }
  CenterType center_type() const { return center_type_; }
  size_t node_count() const { return child_count_.size(); }
  size_t leaf_count() const { return leaf_count_; }
  bool IsLeaf(uint32_t node) const { return child_count_[node] == 0; }
  uint32_t parent(uint32_t node) const { return parent_[node]; }
  int level(uint32_t node) const { return level_[node]; }
  uint32_t first_child(uint32_t node) const { return first_child_[node]; }
  int child_count(uint32_t node) const { return child_count_[node]; }
  // The centre of a node as floats (128 values).
  std::vector<float> Center(uint32_t node) const;
  // CRC-32 of the tree's structure and centres; databases record it to refuse a foreign tree.
  uint32_t fingerprint() const { return fingerprint_; }
  // Bytes held by the centres and the node arrays.
  size_t MemoryBytes() const;
  // The detector combination (features/detect_features.h, e.g. "D", "M+HA+HE") whose
  // descriptors the tree was trained on, normalized; "" when unknown (a format-1 file, or a tree
  // trained from descriptor files). Frames must be described the same way: a recognizer given
  // another combination refuses the tree (issue 15). Not part of the fingerprint.
  const std::string& detectors() const { return detectors_; }
  // Throws std::invalid_argument for an unknown combination; "" clears it.
  void set_detectors(const std::string& detectors);
  // The options those descriptors were extracted with (the DoG first octave above all: a frame
  // described at another one quantizes to other words); nullopt when unknown (a tree trained from
  // descriptor files). Format-2 files with detectors read as the defaults of then (first octave
  // scale 2). Not part of the fingerprint.
  const std::optional<FeatureOptions>& feature_options() const { return feature_options_; }
  void set_feature_options(std::optional<FeatureOptions> options);

  // Persistence in the robotd container (core/binary_format.h), magic "RBDVTREE". Read throws
  // robotd::FileError naming the file for a truncated, corrupt, foreign or inconsistent file.
  // Format 2 records detectors(), format 3 also feature_options(); older files still load
  // (format 1: detectors() "").
  void Write(const std::filesystem::path& path) const;
  static VocabularyTree Read(const std::filesystem::path& path);

 private:
  template <typename Query>
  uint32_t Descend(const Query* descriptor) const;
  // Validates the structure and derives parents, levels, leaf count (and the fingerprint).
  void Index(bool compute_fingerprint = true);

  TreeShape shape_;
  CenterType center_type_ = CenterType::kUint8;
  std::vector<uint32_t> first_child_;
  std::vector<uint16_t> child_count_;
  // node_count x 128 centres (uint8 or float by center_type_), immutable and shared between
  // copies. Owned by a string for a tree built in memory, by the file mapping for a tree that
  // was read (so loading copies nothing; the block is 64-byte aligned within the payload).
  std::shared_ptr<const void> center_owner_;
  const char* center_data_ = nullptr;
  size_t center_bytes_ = 0;
  const uint8_t* centers_u8() const { return reinterpret_cast<const uint8_t*>(center_data_); }
  const float* centers_f32() const { return reinterpret_cast<const float*>(center_data_); }
  void OwnCenters(std::string bytes);
  // What both FromNodes build: the nodes, with the centres as raw bytes of `center_type`.
  static VocabularyTree FromNodeBytes(TreeShape shape, std::vector<uint32_t> first_child,
                                      std::vector<uint16_t> child_count, CenterType center_type,
                                      std::string center_bytes);
  std::vector<uint32_t> parent_;
  std::vector<uint8_t> level_;
  size_t leaf_count_ = 1;
  uint32_t fingerprint_ = 0;
  std::string detectors_;
  std::optional<FeatureOptions> feature_options_;
};

}  // namespace robotd::perception
