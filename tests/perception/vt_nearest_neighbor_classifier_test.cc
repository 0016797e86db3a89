#include <gtest/gtest.h>

#include <stdexcept>

#include "perception/vocabulary_tree/nearest_neighbor_classifier.h"

namespace robotd::perception {
namespace {

// Documents 0..5 with classes a a b b b c.
VocabularyDatabase SixDocuments() {
  std::vector<uint8_t> centers(3 * 128, 0);
  auto tree =
      std::make_shared<VocabularyTree>(VocabularyTree::FromNodes({2, 1}, {1, 0, 0}, {2, 0, 0}, centers));
  VocabularyDatabase database(tree);
  for (const char* label : {"a", "a", "b", "b", "b", "c"}) database.AddDocument(WordHistogram{{1, 1}}, label);
  return database;
}

TEST(NearestNeighborClassifier, MajorityOfKNeighbours) {
  const VocabularyDatabase database = SixDocuments();
  const std::vector<ScoredDocument> ranked{{0, 0.1}, {2, 0.2}, {3, 0.3}, {1, 0.4}, {4, 0.5}};
  NearestNeighborOptions options;
  options.neighbors = 1;
  auto result = ClassifyNearestNeighbors(ranked, database, options);
  ASSERT_TRUE(result.has_class);
  EXPECT_EQ(database.classes()[result.class_index], "a");
  EXPECT_EQ(result.first_votes, 1);
  EXPECT_EQ(result.second_votes, 0);

  options.neighbors = 3;  // a:1, b:2
  result = ClassifyNearestNeighbors(ranked, database, options);
  EXPECT_EQ(database.classes()[result.class_index], "b");
  EXPECT_EQ(result.first_votes, 2);
  EXPECT_EQ(result.second_votes, 1);
  EXPECT_EQ(result.nearest_document, 2u);
  EXPECT_DOUBLE_EQ(result.nearest_distance, 0.2);

  options.neighbors = 4;  // a:2, b:2, the closer neighbour (a) wins the tie
  result = ClassifyNearestNeighbors(ranked, database, options);
  EXPECT_EQ(database.classes()[result.class_index], "a");

  options.neighbors = 50;  // more than ranked: uses all five
  result = ClassifyNearestNeighbors(ranked, database, options);
  EXPECT_EQ(database.classes()[result.class_index], "b");
  EXPECT_EQ(result.first_votes, 3);
}

TEST(NearestNeighborClassifier, DistanceWeightingFavoursCloseNeighbours) {
  const VocabularyDatabase database = SixDocuments();
  // One very close "c", two far "b": unweighted b wins, weighted c wins.
  const std::vector<ScoredDocument> ranked{{5, 0.1}, {2, 1.0}, {3, 1.0}};
  NearestNeighborOptions options;
  options.neighbors = 3;
  EXPECT_EQ(database.classes()[ClassifyNearestNeighbors(ranked, database, options).class_index], "b");
  options.weight_by_distance = true;
  const auto weighted = ClassifyNearestNeighbors(ranked, database, options);
  EXPECT_EQ(database.classes()[weighted.class_index], "c");
  EXPECT_NEAR(weighted.first_votes, 1.0, 1e-9);
  EXPECT_NEAR(weighted.second_votes, 0.2, 1e-6);
}

TEST(NearestNeighborClassifier, RatioFilterOfEquation67) {
  NearestNeighborClassification c;
  c.has_class = true;
  c.first_votes = 4;
  c.second_votes = 2;
  EXPECT_TRUE(PassesRatioFilter(c, 0.8));   // 2 < 3.2
  EXPECT_FALSE(PassesRatioFilter(c, 0.5));  // 2 < 2 fails
  EXPECT_TRUE(PassesRatioFilter(c, 0.51));
  c.second_votes = 0;
  EXPECT_TRUE(PassesRatioFilter(c, 0.0 + 1e-9));
  EXPECT_FALSE(PassesRatioFilter(NearestNeighborClassification{}, 1.0));
  EXPECT_THROW(PassesRatioFilter(c, 1.5), std::invalid_argument);
  EXPECT_THROW(PassesRatioFilter(c, -0.1), std::invalid_argument);
}

TEST(NearestNeighborClassifier, EmptyRankingHasNoClassAndBadKThrows) {
  const VocabularyDatabase database = SixDocuments();
  EXPECT_FALSE(ClassifyNearestNeighbors({}, database, {}).has_class);
  NearestNeighborOptions options;
  options.neighbors = 0;
  EXPECT_THROW(ClassifyNearestNeighbors({}, database, options), std::invalid_argument);
}

}  // namespace
}  // namespace robotd::perception
