#pragma once
// Synthetic SIFT-like descriptors for the vocabulary-tree tests: uint8 vectors drawn around known
// cluster centres, so a test can check what the tree and the database should recover.
#include <cstdint>
#include <opencv2/core.hpp>
#include <random>
#include <vector>

namespace robotd::test_support {

// `groups` far-apart group centres, each with `per_group` sub-centres around it (spread
// `sub_spread` per dimension); rows of a CV_32F matrix (groups * per_group) x 128 in [0, 255].
cv::Mat MakeHierarchicalCenters(int groups, int per_group, double sub_spread, uint64_t seed);

// `count` CV_8U descriptors around centres[cluster] with Gaussian noise of `noise` per dimension.
cv::Mat SampleAround(const cv::Mat& centers, int cluster, int count, double noise, std::mt19937_64& rng);

struct LabelledDescriptors {
  cv::Mat descriptors;       // CV_8U, N x 128
  std::vector<int> cluster;  // the centre each row was drawn around
};
// `per_cluster` samples around every centre, in cluster order.
LabelledDescriptors SampleAllClusters(const cv::Mat& centers, int per_cluster, double noise, uint64_t seed);

}  // namespace robotd::test_support
