#include "navigation/map_path.h"

#include <cmath>
#include <limits>
#include <queue>
#include <stdexcept>
#include <unordered_map>

namespace robotd::navigation {

double EdgeLength(const TopologicalMap& map, const MapEdge& edge) {
  if (edge.length_m) return *edge.length_m;
  const MapNode* a = map.Find(edge.from);
  const MapNode* b = map.Find(edge.to);
  if (a == nullptr || b == nullptr) return std::numeric_limits<double>::infinity();
  return std::hypot(a->pose_hint.x_m - b->pose_hint.x_m, a->pose_hint.y_m - b->pose_hint.y_m);
}

std::optional<MapPath> ShortestPath(const TopologicalMap& map, const std::string& from,
                                    const std::string& to) {
  std::unordered_map<std::string, int> index;
  const std::vector<MapNode>& nodes = map.nodes();
  for (size_t i = 0; i < nodes.size(); ++i) index.emplace(nodes[i].name, static_cast<int>(i));
  for (const std::string* name : {&from, &to}) {
    if (!index.contains(*name)) throw std::invalid_argument("no map node \"" + *name + "\"");
  }
  struct Neighbour {
    int node;
    double length_m;
  };
  std::vector<std::vector<Neighbour>> adjacent(nodes.size());
  for (const MapEdge& edge : map.edges()) {
    if (!edge.traversable) continue;
    const int a = index.at(edge.from), b = index.at(edge.to);
    const double length = EdgeLength(map, edge);
    adjacent[a].push_back({b, length});
    adjacent[b].push_back({a, length});
  }
  const int start = index.at(from), goal = index.at(to);
  std::vector<double> distance(nodes.size(), std::numeric_limits<double>::infinity());
  std::vector<int> previous(nodes.size(), -1);
  using Entry = std::pair<double, int>;
  std::priority_queue<Entry, std::vector<Entry>, std::greater<>> queue;
  distance[start] = 0;
  queue.push({0, start});
  while (!queue.empty()) {
    const auto [d, node] = queue.top();
    queue.pop();
    if (d > distance[node]) continue;
    if (node == goal) break;
    for (const Neighbour& next : adjacent[node]) {
      const double candidate = d + next.length_m;
      if (candidate < distance[next.node]) {
        distance[next.node] = candidate;
        previous[next.node] = node;
        queue.push({candidate, next.node});
      }
    }
  }
  if (!std::isfinite(distance[goal])) return std::nullopt;
  MapPath path;
  path.length_m = distance[goal];
  for (int node = goal; node != -1; node = previous[node])
    path.nodes.insert(path.nodes.begin(), nodes[node].name);
  return path;
}

}  // namespace robotd::navigation
