#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "perception/matching/nearest_neighbors.h"

namespace robotd::perception {
namespace {

cv::Mat RandomDescriptors(int rows, int cols, uint64_t seed) {
  cv::Mat m(rows, cols, CV_32F);
  cv::RNG rng(seed);
  rng.fill(m, cv::RNG::UNIFORM, 0, 1);
  return m;
}

TEST(NearestNeighborsTest, ExactSearchAgreesWithANaiveScan) {
  const cv::Mat database = RandomDescriptors(3000, 32, 1);  // more than one train block
  const cv::Mat queries = RandomDescriptors(300, 32, 2);    // more than one query block
  const auto index = BuildNearestNeighborIndex(database);
  EXPECT_EQ(index->size(), 3000);
  EXPECT_EQ(index->dimensions(), 32);
  const Neighbors found = index->Search(queries, 3);
  ASSERT_EQ(found.indices.rows, 300);
  ASSERT_EQ(found.indices.cols, 3);
  for (int q = 0; q < queries.rows; q += 7) {
    std::vector<std::pair<double, int>> all;
    for (int t = 0; t < database.rows; ++t) all.push_back({cv::norm(queries.row(q), database.row(t)), t});
    std::partial_sort(all.begin(), all.begin() + 3, all.end());
    for (int slot = 0; slot < 3; ++slot) {
      EXPECT_EQ(found.indices.at<int>(q, slot), all[slot].second) << "query " << q << " slot " << slot;
      EXPECT_NEAR(found.distances.at<float>(q, slot), all[slot].first, 1e-4);
    }
  }
}

TEST(NearestNeighborsTest, MissingNeighboursAreMinusOneAtInfinity) {
  const cv::Mat database = RandomDescriptors(2, 8, 3);
  for (NeighborSearchKind kind : {NeighborSearchKind::kExact, NeighborSearchKind::kKdForest}) {
    NeighborSearchOptions options;
    options.kind = kind;
    const auto index = BuildNearestNeighborIndex(database, options);
    const Neighbors found = index->Search(database, 4);
    for (int q = 0; q < 2; ++q) {
      EXPECT_EQ(found.indices.at<int>(q, 0), q);
      EXPECT_NEAR(found.distances.at<float>(q, 0), 0, 1e-3);
      EXPECT_EQ(found.indices.at<int>(q, 2), -1);
      EXPECT_EQ(found.distances.at<float>(q, 3), std::numeric_limits<float>::infinity());
    }
  }
  const auto empty = BuildNearestNeighborIndex(cv::Mat(0, 8, CV_32F));
  EXPECT_EQ(empty->Search(database, 1).indices.at<int>(1, 0), -1);
}

TEST(NearestNeighborsTest, KdForestFindsPerturbedCopiesAndIsRepeatable) {
  const cv::Mat database = RandomDescriptors(2000, 64, 4);
  cv::Mat queries = database.rowRange(0, 200).clone();
  cv::Mat noise(queries.size(), CV_32F);
  cv::RNG(5).fill(noise, cv::RNG::NORMAL, 0, 0.02);
  queries += noise;
  NeighborSearchOptions options;
  options.kind = NeighborSearchKind::kKdForest;
  options.checks = 128;
  options.seed = 11;
  const Neighbors exact = BuildNearestNeighborIndex(database)->Search(queries, 2);
  const Neighbors first = BuildNearestNeighborIndex(database, options)->Search(queries, 2);
  const Neighbors second = BuildNearestNeighborIndex(database, options)->Search(queries, 2);
  EXPECT_GT(NearestNeighborRecall(exact, first), 0.95);
  EXPECT_EQ(cv::norm(first.indices, second.indices, cv::NORM_INF), 0) << "same seed, same forest";
  EXPECT_DOUBLE_EQ(NearestNeighborRecall(exact, exact), 1.0);
}

TEST(NearestNeighborsTest, RecallCountsOnlyTrueFirstNeighbours) {
  Neighbors truth{(cv::Mat_<int>(2, 1) << 3, 4), (cv::Mat_<float>(2, 1) << 0.1f, 0.2f)};
  Neighbors guess{(cv::Mat_<int>(2, 1) << 3, 7), (cv::Mat_<float>(2, 1) << 0.1f, 0.5f)};
  EXPECT_DOUBLE_EQ(NearestNeighborRecall(truth, guess), 0.5);
}

TEST(NearestNeighborsTest, WrongDescriptorTypesAreRejected) {
  EXPECT_THROW(BuildNearestNeighborIndex(cv::Mat(4, 128, CV_8U, cv::Scalar(1))), InvalidDescriptorsError);
  EXPECT_THROW(BuildNearestNeighborIndex(cv::Mat()), InvalidDescriptorsError);
  const auto index = BuildNearestNeighborIndex(RandomDescriptors(10, 16, 6));
  EXPECT_THROW(index->Search(RandomDescriptors(3, 8, 7), 2), InvalidDescriptorsError);
  EXPECT_THROW(index->Search(cv::Mat(3, 16, CV_64F, cv::Scalar(0)), 2), InvalidDescriptorsError);
  EXPECT_THROW(index->Search(RandomDescriptors(3, 16, 7), 0), std::invalid_argument);
  NeighborSearchOptions bad;
  bad.kind = NeighborSearchKind::kKdForest;
  bad.checks = 0;
  EXPECT_THROW(BuildNearestNeighborIndex(RandomDescriptors(10, 16, 6), bad), std::invalid_argument);
}

}  // namespace
}  // namespace robotd::perception
