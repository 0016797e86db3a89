// Shortest paths on the map: measured lengths, pose-hint lengths, blocked edges, unreachable goals.
#include "navigation/map_path.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "support/error_of.h"

namespace robotd::navigation {
namespace map_path_test {

MapNode At(const std::string& name, double x, double y) {
  MapNode node;
  node.name = name;
  node.pose_hint = {x, y, 0};
  return node;
}

// a - b - d is 2 + 2 by pose hints; a - c - d is 1 + 1 measured; e is on its own.
TopologicalMap Diamond() {
  TopologicalMap map;
  map.AddNode(At("a", 0, 0));
  map.AddNode(At("b", 2, 0));
  map.AddNode(At("c", 0, 2));
  map.AddNode(At("d", 2, 2));
  map.AddNode(At("e", 9, 9));
  map.Link("a", "b");
  map.Link("b", "d");
  map.Link("a", "c", 1.0);
  map.Link("c", "d", 1.0);
  return map;
}

TEST(MapPath, TakesTheShortestByLength) {
  const TopologicalMap map = Diamond();
  const std::optional<MapPath> path = ShortestPath(map, "a", "d");
  ASSERT_TRUE(path.has_value());
  EXPECT_EQ(path->nodes, (std::vector<std::string>{"a", "c", "d"}));
  EXPECT_DOUBLE_EQ(path->length_m, 2.0);
  EXPECT_DOUBLE_EQ(EdgeLength(map, *map.FindEdge("a", "b")), 2.0);  // from the pose hints
}

TEST(MapPath, AvoidsBlockedEdgesAndWalksEdgesBothWays) {
  TopologicalMap map = Diamond();
  map.Link("c", "d", 1.0, /*traversable=*/false);
  const std::optional<MapPath> path = ShortestPath(map, "d", "a");
  ASSERT_TRUE(path.has_value());
  EXPECT_EQ(path->nodes, (std::vector<std::string>{"d", "b", "a"}));
  EXPECT_DOUBLE_EQ(path->length_m, 4.0);
}

TEST(MapPath, UnreachableAndUnknownNodes) {
  const TopologicalMap map = Diamond();
  EXPECT_FALSE(ShortestPath(map, "a", "e").has_value());
  const std::optional<MapPath> self = ShortestPath(map, "b", "b");
  ASSERT_TRUE(self.has_value());
  EXPECT_EQ(self->nodes, (std::vector<std::string>{"b"}));
  EXPECT_THAT(test_support::ErrorOf<std::invalid_argument>([&] { ShortestPath(map, "a", "attic"); }),
              ::testing::HasSubstr("attic"));
}

}  // namespace map_path_test
}  // namespace robotd::navigation
