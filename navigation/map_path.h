#pragma once
// Shortest paths on the topological map (Dijkstra) for "go to node": over traversable edges,
// each weighing its measured length, or the distance between its nodes' pose hints when it has
// none.
#include <optional>
#include <string>
#include <vector>

#include "navigation/topological_map.h"

namespace robotd::navigation {

struct MapPath {
  std::vector<std::string> nodes;  // from the start to the goal, both included
  double length_m = 0;
};

// Length Dijkstra uses for an edge.
double EdgeLength(const TopologicalMap& map, const MapEdge& edge);

// The shortest path, or nullopt when the goal cannot be reached. Throws std::invalid_argument
// naming a node that is not in the map.
std::optional<MapPath> ShortestPath(const TopologicalMap& map, const std::string& from,
                                    const std::string& to);

}  // namespace robotd::navigation
