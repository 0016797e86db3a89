#include "navigation/localization.h"

#include <gtest/gtest.h>

#include <cmath>

#include "navigation/support/localization_synthetic_places.h"

namespace robotd::navigation {
namespace localization_test {

using synthetic_places::FloorPose;

struct World {
  std::vector<synthetic_places::SyntheticRoom> rooms;
  std::vector<MapPlace> nodes;
};

World MakeWorld(int rooms) {
  World world;
  for (int i = 0; i < rooms; ++i) {
    world.rooms.push_back(synthetic_places::MakeRoom(250, 3.0 + 0.3 * i, 100 + static_cast<uint64_t>(i)));
    synthetic_places::ViewOptions view;
    view.seed = 200 + static_cast<uint64_t>(i);
    world.nodes.push_back(
        {"room" + std::to_string(i), synthetic_places::ViewRoom(world.rooms.back(), {0, 0, 0.1 * i}, view)});
  }
  return world;
}

PlaceSignature Query(const World& world, int room, const FloorPose& pose, uint64_t seed) {
  synthetic_places::ViewOptions view;
  view.seed = seed;
  view.clutter = 80;
  return synthetic_places::ViewRoom(world.rooms[static_cast<size_t>(room)], pose, view);
}

LocalizerOptions SmallTreeOptions() {
  LocalizerOptions options;
  options.vocabulary.shape = {10, 3};  // 1,000 leaves for 8 x 250 descriptors
  return options;
}

TEST(LocalizationTest, ReRankingFindsTheSameNodesAsExhaustive) {
  const World world = MakeWorld(8);
  const auto vocabulary = BuildPlaceVocabulary(world.nodes, SmallTreeOptions().vocabulary);
  LocalizerOptions reranked_options = SmallTreeOptions();
  reranked_options.top_k = 3;
  LocalizerOptions exhaustive_options = SmallTreeOptions();
  exhaustive_options.mode = VerificationMode::kExhaustive;
  const Localizer reranked(world.nodes, vocabulary, reranked_options);
  const Localizer exhaustive(world.nodes, vocabulary, exhaustive_options);
  EXPECT_TRUE(reranked.vocabulary_current());
  for (int room = 0; room < 8; ++room) {
    const FloorPose pose{0.4 * std::cos(room), -0.5 * std::sin(room), 1.0 - 0.3 * room};
    const PlaceSignature query = Query(world, room, pose, 300 + static_cast<uint64_t>(room));
    const LocalizationResult a = reranked.Localize(query);
    const LocalizationResult b = exhaustive.Localize(query);
    EXPECT_TRUE(a.reranked);
    EXPECT_FALSE(b.reranked);
    EXPECT_EQ(a.verified.size(), 3u);
    EXPECT_EQ(b.verified.size(), 8u);
    EXPECT_EQ(a.ranking.front(), room);  // random descriptors: the tree is never wrong here
    ASSERT_TRUE(a.localized);
    EXPECT_EQ(a.node, room);
    EXPECT_EQ(a.node_name, "room" + std::to_string(room));
    EXPECT_EQ(b.node, a.node);
    EXPECT_EQ(b.inliers, a.inliers);
    EXPECT_NE(a.runner_up, a.node);
    EXPECT_GT(a.confidence, 0.8);
    EXPECT_LT(std::abs(WrapAngle(a.yaw_rad - (pose.heading_rad - 0.1 * room))), 0.01);
    EXPECT_GT(a.timings.total_s, 0);
    EXPECT_GE(a.timings.total_s, a.timings.matching_s + a.timings.verification_s + a.timings.reranking_s);
  }
}

TEST(LocalizationTest, StaleOrMissingVocabularyFallsBackToExhaustiveAndIsRebuilt) {
  const World world = MakeWorld(6);
  std::vector<MapPlace> older(world.nodes.begin(), world.nodes.begin() + 4);
  const auto stale = BuildPlaceVocabulary(older, SmallTreeOptions().vocabulary);
  for (auto vocabulary : {stale, std::shared_ptr<const perception::VocabularyDatabase>()}) {
    Localizer localizer(world.nodes, vocabulary, SmallTreeOptions());
    EXPECT_FALSE(localizer.vocabulary_current());
    const PlaceSignature query = Query(world, 5, {0.3, 0.2, -0.5}, 17);
    const LocalizationResult result = localizer.Localize(query);
    EXPECT_FALSE(result.reranked);
    EXPECT_EQ(result.verified.size(), 6u);
    ASSERT_EQ(result.warnings.size(), 1u);
    EXPECT_NE(result.warnings[0].find("every node is verified"), std::string::npos);
    EXPECT_EQ(result.node, 5);
    localizer.RebuildVocabulary();
    EXPECT_TRUE(localizer.vocabulary_current());
    const LocalizationResult again = localizer.Localize(query);
    EXPECT_TRUE(again.reranked);
    EXPECT_TRUE(again.warnings.empty());
    EXPECT_EQ(again.node, 5);
  }
}

TEST(LocalizationTest, CorruptNodeIsSkippedWithAWarning) {
  World world = MakeWorld(5);
  world.nodes[2].signature.descriptors = world.nodes[2].signature.descriptors.rowRange(0, 10).clone();
  Localizer localizer(world.nodes, nullptr, SmallTreeOptions());
  ASSERT_EQ(localizer.construction_warnings().size(), 1u);
  EXPECT_NE(localizer.construction_warnings()[0].find("room2"), std::string::npos);
  localizer.RebuildVocabulary();
  EXPECT_TRUE(localizer.vocabulary_current());
  for (int room : {0, 1, 3, 4}) {
    const LocalizationResult result = localizer.Localize(Query(world, room, {0.2, -0.3, 0.4}, 40 + room));
    EXPECT_EQ(result.node, room);
  }
  // A query from the corrupt node's room cannot find it and is not confident.
  const LocalizationResult lost = localizer.Localize(Query(world, 2, {0.2, -0.3, 0.4}, 50));
  EXPECT_NE(lost.node, 2);
  EXPECT_LT(lost.confidence, 0.5);
}

TEST(LocalizationTest, AnyTimeStopsAtAConvincingNode) {
  const World world = MakeWorld(8);
  LocalizerOptions options = SmallTreeOptions();
  options.mode = VerificationMode::kAnyTime;
  Localizer localizer(world.nodes, nullptr, options);
  localizer.RebuildVocabulary();
  const LocalizationResult result = localizer.Localize(Query(world, 6, {-0.3, 0.5, 2.0}, 61));
  EXPECT_EQ(result.node, 6);
  EXPECT_EQ(result.verified.size(), 2u);  // the best re-ranked node convinces; min_verified = 2
  options.time_budget_s = 1e-9;
  options.min_verified = 1;
  Localizer hurried(world.nodes, localizer.vocabulary(), options);
  const LocalizationResult first_only = hurried.Localize(Query(world, 6, {-0.3, 0.5, 2.0}, 61));
  EXPECT_EQ(first_only.verified.size(), 1u);
  EXPECT_EQ(first_only.node, 6);
}

TEST(LocalizationTest, UnknownPlaceHasLowConfidenceAndSingleViewsLocalize) {
  World world;
  for (int i = 0; i < 6; ++i) {
    world.rooms.push_back(synthetic_places::MakeRoom(800, 3.5, 500 + static_cast<uint64_t>(i)));
    world.nodes.push_back(
        {"room" + std::to_string(i), synthetic_places::ViewRoom(world.rooms.back(), {0, 0, 0}, {})});
  }
  Localizer localizer(world.nodes, nullptr, SmallTreeOptions());
  localizer.RebuildVocabulary();
  const auto elsewhere = synthetic_places::MakeRoom(250, 3.0, 999);
  const LocalizationResult unknown = localizer.Localize(synthetic_places::ViewRoom(elsewhere, {0, 0, 0}, {}));
  EXPECT_LT(unknown.confidence, 0.3);
  int correct = 0;
  for (int room = 0; room < 6; ++room) {
    const PlaceSignature view =
        SelectSector(Query(world, room, {0.5, 0.1, 0.7}, 70 + room), 0.3 * room - 1, M_PI / 4);
    const LocalizationResult result = localizer.Localize(view);
    correct += result.node == room;
    EXPECT_GT(result.confidence, unknown.confidence)
        << room << ": " << result.inliers << " inliers, " << view.size() << " features";
  }
  EXPECT_EQ(correct, 6);
}

TEST(LocalizationTest, OptionsAreChecked) {
  LocalizerOptions options;
  options.top_k = 0;
  EXPECT_THROW(Localizer({}, nullptr, options), std::invalid_argument);
  options = {};
  options.detectors = "M+XX";
  EXPECT_THROW(options.Check(), std::invalid_argument);
  options = {};
  options.vocabulary.shape.branch_factor = 1;
  EXPECT_THROW(options.Check(), std::invalid_argument);
  EXPECT_DOUBLE_EQ(LocalizationConfidence(0, 0, 10), 0);
  EXPECT_LT(LocalizationConfidence(50, 49, 10), 0.05);
  EXPECT_GT(LocalizationConfidence(200, 5, 10), 0.9);
}

}  // namespace localization_test
}  // namespace robotd::navigation
