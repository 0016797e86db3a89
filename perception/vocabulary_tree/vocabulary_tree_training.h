#pragma once
// Training of a vocabulary tree by hierarchical k-means (Nister and Stewenius 2006, thesis
// ch. 6): the descriptors are clustered into k groups, then each group recursively, to depth L.
//
// This is the one algorithm in perception/ allowed to use threads: it is an offline path (the
// train_vocabulary tool) that must cope with millions of descriptors. The result does not depend
// on the thread count: each node draws from its own seeded generator and every mean is summed
// in descriptor order.
#include <cstdint>
#include <functional>
#include <opencv2/core.hpp>

#include "perception/vocabulary_tree/vocabulary_tree.h"

namespace robotd::perception {

// How the trained centres are stored.
enum class CenterStorage {
  kSameAsInput,  // uint8 for CV_8U descriptors, float for CV_32F
  kUint8,        // rounded means; requires every input value in [0, 255] (true of SIFT)
  kFloat32,
};

struct VocabularyTrainingOptions {
  TreeShape shape;             // k and L; thesis 6.2: 10 x 4 for tuning, 9 x 4 selected
  int max_iterations = 10;     // Lloyd iterations per node at most, so training always ends
  uint64_t seed = 1;           // k-means++ seeding; same seed, same data -> same tree
  int seeding_candidates = 0;  // D^2 draws per seed, the best kept (greedy k-means++);
                               // 0 = 2 + ln k (Arthur & Vassilvitskii 2007), 1 = plain k-means++
  int num_threads = 0;         // assignment threads; 0 = std::thread::hardware_concurrency()
  CenterStorage centers = CenterStorage::kSameAsInput;
  size_t parallel_node_size = 20000;  // nodes with at least this many descriptors split their own
                                      // assignment across threads; smaller nodes run side by side

  void Check() const;  // throws std::invalid_argument naming the field
};

struct TrainingProgress {
  int level = 0;        // level being clustered, 0 = the root's split
  int depth = 0;        // levels in total
  double fraction = 0;  // estimate of the work done, 0..1
};
// Called from the thread that called TrainVocabularyTree, a few times per second at most (at
// least once per level). It may throw to abandon the training (a cancellation): the exception
// reaches the caller after every helper thread has been joined.
using TrainingProgressCallback = std::function<void(const TrainingProgress&)>;

// Trains a tree on an N x 128 CV_8U or CV_32F matrix. A node with fewer descriptors than the
// branch factor stays a leaf, and a node whose descriptors hold fewer than k distinct values gets
// fewer children, so small or repetitive data give a smaller tree instead of empty words.
// Throws std::invalid_argument for a bad matrix or option (the message names it).
VocabularyTree TrainVocabularyTree(const cv::Mat& descriptors, const VocabularyTrainingOptions& options,
                                   const TrainingProgressCallback& progress = {});

}  // namespace robotd::perception
