#include "perception/vocabulary_tree/vocabulary_tree_training.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <map>
#include <set>
#include <stdexcept>

#include "core/cancellation.h"
#include "perception/support/vt_synthetic_descriptors.h"
#include "support/error_of.h"

namespace robotd::perception {
namespace vocabulary_tree_training_test {

using test_support::MakeHierarchicalCenters;
using test_support::SampleAllClusters;

// A tree of `shape` trained on one thread (the default uses every core).
VocabularyTrainingOptions SingleThreaded(TreeShape shape) {
  VocabularyTrainingOptions options;
  options.shape = shape;
  options.num_threads = 1;
  return options;
}

// Every cluster lands in exactly one leaf and no two clusters share one.
void ExpectClustersRecovered(const VocabularyTree& tree, const test_support::LabelledDescriptors& data,
                             int clusters) {
  const std::vector<uint32_t> leaves = tree.QuantizeToLeaves(data.descriptors);
  std::map<int, std::set<uint32_t>> leaves_of_cluster;
  std::map<uint32_t, std::set<int>> clusters_of_leaf;
  for (size_t i = 0; i < leaves.size(); ++i) {
    leaves_of_cluster[data.cluster[i]].insert(leaves[i]);
    clusters_of_leaf[leaves[i]].insert(data.cluster[i]);
  }
  ASSERT_EQ(leaves_of_cluster.size(), static_cast<size_t>(clusters));
  for (const auto& [cluster, leaf_set] : leaves_of_cluster)
    EXPECT_EQ(leaf_set.size(), 1u) << "cluster " << cluster;
  for (const auto& [leaf, cluster_set] : clusters_of_leaf)
    EXPECT_EQ(cluster_set.size(), 1u) << "leaf " << leaf;
}

TEST(VocabularyTreeTraining, FlatTreeRecoversClusters) {
  const cv::Mat centers = MakeHierarchicalCenters(8, 1, 0, 11);
  const auto data = SampleAllClusters(centers, 60, 6.0, 12);
  VocabularyTrainingOptions options = SingleThreaded({8, 1});
  const VocabularyTree tree = TrainVocabularyTree(data.descriptors, options);
  EXPECT_EQ(tree.leaf_count(), 8u);
  EXPECT_EQ(tree.node_count(), 9u);
  ExpectClustersRecovered(tree, data, 8);
}

TEST(VocabularyTreeTraining, HierarchyRecoversGroupsAndSubClusters) {
  const cv::Mat centers = MakeHierarchicalCenters(4, 4, 12.0, 21);
  const auto data = SampleAllClusters(centers, 40, 4.0, 22);
  VocabularyTrainingOptions options = SingleThreaded({4, 2});
  const VocabularyTree tree = TrainVocabularyTree(data.descriptors, options);
  EXPECT_EQ(tree.node_count(), 1u + 4u + 16u);
  ExpectClustersRecovered(tree, data, 16);
  // The first level separates the groups: sub-clusters of one group share their level-1 node.
  const std::vector<uint32_t> leaves = tree.QuantizeToLeaves(data.descriptors);
  for (size_t i = 0; i < leaves.size(); ++i) {
    for (size_t j = i + 1; j < leaves.size(); j += 37) {
      const bool same_group = data.cluster[i] / 4 == data.cluster[j] / 4;
      EXPECT_EQ(tree.parent(leaves[i]) == tree.parent(leaves[j]), same_group);
    }
  }
}

TEST(VocabularyTreeTraining, SameTreeForAnyThreadCount) {
  const cv::Mat centers = MakeHierarchicalCenters(6, 5, 30.0, 31);
  const auto data = SampleAllClusters(centers, 30, 12.0, 32);
  VocabularyTrainingOptions options = SingleThreaded({3, 3});
  options.seed = 5;
  const VocabularyTree serial = TrainVocabularyTree(data.descriptors, options);
  options.num_threads = 3;
  options.parallel_node_size = 100;  // the root splits its own assignment, deeper nodes run side by side
  const VocabularyTree parallel = TrainVocabularyTree(data.descriptors, options);
  EXPECT_EQ(serial.node_count(), parallel.node_count());
  EXPECT_EQ(serial.fingerprint(), parallel.fingerprint());
  options.seed = 6;
  const VocabularyTree other_seed = TrainVocabularyTree(data.descriptors, options);
  EXPECT_NE(serial.fingerprint(), other_seed.fingerprint());
}

TEST(VocabularyTreeTraining, SmallOrRepetitiveDataGiveSmallerTree) {
  const cv::Mat centers = MakeHierarchicalCenters(2, 1, 0, 41);
  VocabularyTrainingOptions options = SingleThreaded({10, 3});
  // Fewer descriptors than the branch factor: the root stays a leaf.
  const auto few = SampleAllClusters(centers, 2, 3.0, 42);
  EXPECT_EQ(TrainVocabularyTree(few.descriptors, options).node_count(), 1u);
  // Two distinct values repeated: two children, each a leaf.
  cv::Mat repeated;
  cv::Mat two;
  centers.convertTo(two, CV_8U);
  cv::repeat(two, 50, 1, repeated);
  const VocabularyTree tree = TrainVocabularyTree(repeated, options);
  EXPECT_EQ(tree.node_count(), 3u);
  EXPECT_EQ(tree.child_count(VocabularyTree::kRoot), 2);
}

TEST(VocabularyTreeTraining, CentreStorageFollowsInputOrOption) {
  const cv::Mat centers = MakeHierarchicalCenters(3, 1, 0, 51);
  const auto data = SampleAllClusters(centers, 20, 3.0, 52);
  VocabularyTrainingOptions options = SingleThreaded({3, 1});
  EXPECT_EQ(TrainVocabularyTree(data.descriptors, options).center_type(), CenterType::kUint8);
  cv::Mat as_float;
  data.descriptors.convertTo(as_float, CV_32F);
  const VocabularyTree float_tree = TrainVocabularyTree(as_float, options);
  EXPECT_EQ(float_tree.center_type(), CenterType::kFloat32);
  options.centers = CenterStorage::kUint8;
  const VocabularyTree byte_tree = TrainVocabularyTree(as_float, options);
  EXPECT_EQ(byte_tree.center_type(), CenterType::kUint8);
  EXPECT_EQ(byte_tree.QuantizeToLeaves(as_float), float_tree.QuantizeToLeaves(as_float));
  cv::Mat unit = as_float / 512.0 - 0.2;  // negative values cannot be stored as bytes
  EXPECT_THROW(TrainVocabularyTree(unit, options), std::invalid_argument);
}

TEST(VocabularyTreeTraining, RejectsBadInputWithMessage) {
  VocabularyTrainingOptions options;
  EXPECT_THROW(TrainVocabularyTree(cv::Mat(), options), std::invalid_argument);
  EXPECT_THROW(TrainVocabularyTree(cv::Mat(10, 64, CV_8U, cv::Scalar(1)), options), std::invalid_argument);
  EXPECT_THROW(TrainVocabularyTree(cv::Mat(10, 128, CV_16U, cv::Scalar(1)), options), std::invalid_argument);
  options.shape.branch_factor = 1;
  EXPECT_THAT(test_support::ErrorOf<std::invalid_argument>(
                  [&] { TrainVocabularyTree(cv::Mat(10, 128, CV_8U, cv::Scalar(1)), options); }),
              ::testing::HasSubstr("branch_factor"));
  options.shape.branch_factor = 4;
  options.max_iterations = 0;
  EXPECT_THROW(TrainVocabularyTree(cv::Mat(10, 128, CV_8U, cv::Scalar(1)), options), std::invalid_argument);
}

TEST(VocabularyTreeTraining, ReportsMonotoneProgressEndingAtOne) {
  const cv::Mat centers = MakeHierarchicalCenters(4, 3, 20.0, 61);
  const auto data = SampleAllClusters(centers, 20, 5.0, 62);
  VocabularyTrainingOptions options;
  options.shape = {3, 2};
  options.num_threads = 2;
  std::vector<double> fractions;
  TrainVocabularyTree(data.descriptors, options, [&](const TrainingProgress& p) {
    EXPECT_EQ(p.depth, 2);
    fractions.push_back(p.fraction);
  });
  ASSERT_FALSE(fractions.empty());
  for (size_t i = 1; i < fractions.size(); ++i) EXPECT_GE(fractions[i], fractions[i - 1]);
  EXPECT_DOUBLE_EQ(fractions.back(), 1.0);
}

TEST(VocabularyTreeTraining, AProgressCallbackThatThrowsAbandonsTheTrainingAtAnyPoint) {
  const cv::Mat centers = MakeHierarchicalCenters(6, 5, 30.0, 71);
  const auto data = SampleAllClusters(centers, 30, 12.0, 72);
  VocabularyTrainingOptions options = SingleThreaded({3, 3});
  options.num_threads = 3;
  options.parallel_node_size = 100;  // both the shared and the side-by-side paths report
  int calls = 0;
  TrainVocabularyTree(data.descriptors, options, [&](const TrainingProgress&) { ++calls; });
  ASSERT_GE(calls, 2);
  // Thrown from each report in turn, the last one included: the exception reaches the caller
  // (helper threads joined, no std::terminate).
  for (int cancel_at = 1; cancel_at <= calls; ++cancel_at) {
    int seen = 0;
    EXPECT_THROW(TrainVocabularyTree(data.descriptors, options,
                                     [&](const TrainingProgress&) {
                                       if (++seen == cancel_at) throw Cancelled("training");
                                     }),
                 Cancelled)
        << "cancelled at report " << cancel_at << " of " << calls;
  }
}

}  // namespace vocabulary_tree_training_test
}  // namespace robotd::perception
