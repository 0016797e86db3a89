#include "navigation/topological_map.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <stdexcept>

#include "core/binary_format.h"
#include "core/logging.h"
#include "core/utc_time.h"
#include "navigation/internal/map_records.h"

namespace robotd::navigation {

namespace topological_map_cc {

constexpr char kMapMagic[9] = "RBDTOMAP";
constexpr size_t kContainerHeaderBytes = 8 + 4 + 8 + 4;  // magic, version, size, CRC (core/binary_format.h)

void CheckName(const std::string& name) {
  if (name.empty()) throw std::invalid_argument("map node name must not be empty");
  if (name.size() > 128) throw std::invalid_argument("map node name longer than 128 bytes: \"" + name + "\"");
  for (char c : name) {
    if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) {
      throw std::invalid_argument("map node name with a control character: \"" + name + "\"");
    }
  }
}

bool SameEdge(const MapEdge& edge, const std::string& a, const std::string& b) {
  return (edge.from == a && edge.to == b) || (edge.from == b && edge.to == a);
}

}  // namespace topological_map_cc

using namespace topological_map_cc;

const NodeSection* MapNode::FindSection(uint32_t tag) const {
  for (const NodeSection& section : sections) {
    if (section.tag == tag) return &section;
  }
  return nullptr;
}

void MapNode::SetSection(uint32_t tag, std::string bytes) {
  for (NodeSection& section : sections) {
    if (section.tag == tag) {
      section.bytes = std::move(bytes);
      return;
    }
  }
  sections.push_back({tag, std::move(bytes)});
}

TopologicalMap TopologicalMap::Load(const std::filesystem::path& path) {
  const std::string source = path.string();
  TopologicalMap map;
  map.loaded_from_ = path;
  internal::ParsedPayload parsed;
  try {
    // Mapped, not copied: a 1,000-node map is several hundred MB.
    const MappedContainer container(path, std::string_view(kMapMagic, 8), {kFormatVersion});
    parsed = internal::ParsePayload(container.payload(), source, false);
  } catch (const FileError& error) {
    // A file whose header is sound but whose payload is damaged or cut short: salvage the records
    // that check out. Anything else (missing, not a map, another version) is refused whole.
    std::string contents;
    try {
      contents = ReadWholeFile(path);
    } catch (const FileError&) {
      throw error;
    }
    if (contents.size() < kContainerHeaderBytes || contents.compare(0, 8, kMapMagic, 8) != 0) throw;
    uint32_t version = 0;
    std::memcpy(&version, contents.data() + 8, 4);
    if (version != kFormatVersion) throw;
    Logger("navigation")->warn("{}; reading the nodes that are intact", error.what());
    parsed = internal::ParsePayload(std::string_view(contents).substr(kContainerHeaderBytes), source, true);
    if (parsed.damage.empty()) parsed.damage.push_back({"", error.what()});
  }
  map.damage_ = std::move(parsed.damage);
  map.nodes_.reserve(parsed.nodes.size());
  for (MapNode& node : parsed.nodes) {
    if (map.Find(node.name) != nullptr) {
      map.damage_.push_back({node.name, "stored twice; the first copy was kept"});
      continue;
    }
    map.nodes_.push_back(std::move(node));
  }
  if (parsed.has_meta && parsed.expected_nodes > map.nodes_.size()) {
    size_t named = 0;
    for (const MapDamage& damage : map.damage_) named += damage.node.empty() ? 0 : 1;
    const size_t missing = parsed.expected_nodes - map.nodes_.size();
    if (missing > named) {
      map.damage_.push_back({"", std::to_string(missing - named) + " node(s) of " +
                                     std::to_string(parsed.expected_nodes) + " unaccounted for"});
    }
  }
  for (MapEdge& edge : parsed.edges) {
    // The same checks as Link(): a file is held to what the API would have let it contain.
    std::string problem = map.EdgeProblem(edge.from, edge.to, edge.length_m);
    if (problem.empty() && map.FindEdge(edge.from, edge.to) != nullptr) problem = "stored twice; the first copy was kept";
    if (!problem.empty()) {
      map.damage_.push_back({"", "edge " + edge.from + " - " + edge.to + " dropped: " + problem});
      continue;
    }
    map.edges_.push_back(std::move(edge));
  }
  for (const MapDamage& damage : map.damage_) {
    if (damage.node.empty()) {
      Logger("navigation")->error("map {}: {}", source, damage.reason);
    } else {
      Logger("navigation")->error("map {}: node \"{}\" skipped: {}", source, damage.node, damage.reason);
    }
  }
  return map;
}

TopologicalMap TopologicalMap::LoadIfExists(const std::filesystem::path& path) {
  std::error_code error;
  if (!std::filesystem::exists(path, error)) return TopologicalMap();
  return Load(path);
}

void TopologicalMap::Save(const std::filesystem::path& path, const MapSaveOptions& options) {
  if (!damage_.empty() && kept_damaged_file_.empty() && !loaded_from_.empty()) {
    std::filesystem::path kept = loaded_from_;
    kept += ".damaged-" + UtcFileStamp();
    std::error_code error;
    std::filesystem::copy_file(loaded_from_, kept, std::filesystem::copy_options::overwrite_existing, error);
    if (error) {
      throw FileError(loaded_from_.string() + ": loaded with damage and cannot be kept aside as " +
                      kept.string() + " (" + error.message() + "); not rewriting it");
    }
    kept_damaged_file_ = kept;
    Logger("navigation")
        ->warn("map {} was loaded with damage; the damaged file is kept as {}", loaded_from_.string(),
               kept.string());
  }
  std::string payload;
  BinaryWriter meta;
  meta.Put<uint64_t>(nodes_.size());
  meta.Put<uint64_t>(edges_.size());
  internal::AppendRecord(payload, internal::kMetaRecord, "", meta.bytes());
  for (const MapNode& node : nodes_) {
    internal::AppendRecord(payload, internal::kNodeRecord, node.name, internal::EncodeNode(node, options));
  }
  internal::AppendRecord(payload, internal::kEdgesRecord, "", internal::EncodeEdges(edges_));
  WriteContainer(path, std::string_view(kMapMagic, 8), kFormatVersion, payload);
}

void TopologicalMap::AddNode(MapNode node, bool replace) {
  CheckName(node.name);
  if (static_cast<size_t>(node.signature.descriptors.rows) != node.signature.features.size()) {
    throw std::invalid_argument("map node \"" + node.name + "\": descriptors do not match its features");
  }
  if (MapNode* existing = Find(node.name)) {
    if (!replace) throw std::invalid_argument("map node \"" + node.name + "\" exists already");
    *existing = std::move(node);
    return;
  }
  nodes_.push_back(std::move(node));
}

bool TopologicalMap::Remove(const std::string& name) {
  const auto it =
      std::find_if(nodes_.begin(), nodes_.end(), [&](const MapNode& n) { return n.name == name; });
  if (it == nodes_.end()) return false;
  nodes_.erase(it);
  std::erase_if(edges_, [&](const MapEdge& edge) { return edge.from == name || edge.to == name; });
  return true;
}

std::string TopologicalMap::EdgeProblem(const std::string& from, const std::string& to,
                                       std::optional<double> length_m) const {
  for (const std::string* name : {&from, &to}) {
    if (Find(*name) == nullptr) return "no map node \"" + *name + "\"";
  }
  if (from == to) return "an edge needs two different nodes, got \"" + from + "\" twice";
  if (length_m && !(*length_m >= 0 && std::isfinite(*length_m))) {
    return "edge length must be a finite non-negative number of metres";
  }
  return "";
}

void TopologicalMap::Link(const std::string& from, const std::string& to, std::optional<double> length_m,
                          bool traversable) {
  if (std::string problem = EdgeProblem(from, to, length_m); !problem.empty()) {
    throw std::invalid_argument(problem);
  }
  for (MapEdge& edge : edges_) {
    if (SameEdge(edge, from, to)) {
      edge = {from, to, traversable, length_m};
      return;
    }
  }
  edges_.push_back({from, to, traversable, length_m});
}

bool TopologicalMap::Unlink(const std::string& from, const std::string& to) {
  return std::erase_if(edges_, [&](const MapEdge& edge) { return SameEdge(edge, from, to); }) > 0;
}

const MapNode* TopologicalMap::Find(const std::string& name) const {
  for (const MapNode& node : nodes_) {
    if (node.name == name) return &node;
  }
  return nullptr;
}

MapNode* TopologicalMap::Find(const std::string& name) {
  return const_cast<MapNode*>(static_cast<const TopologicalMap*>(this)->Find(name));
}

std::vector<std::string> TopologicalMap::List() const {
  std::vector<std::string> names;
  for (const MapNode& node : nodes_) names.push_back(node.name);
  return names;
}

const MapEdge* TopologicalMap::FindEdge(const std::string& a, const std::string& b) const {
  for (const MapEdge& edge : edges_) {
    if (SameEdge(edge, a, b)) return &edge;
  }
  return nullptr;
}

}  // namespace robotd::navigation
