// The topological map file (navigation/topological_map.h Load, records in
// navigation/internal/map_records.h): byte 0 picks a sound or a broken container CRC (the
// salvage path that reads record by record), the rest is the payload. Any payload loads (with
// its damage listed) or is refused with a FileError; a map that loads can be saved and loads
// again with the same nodes and edges.
#include <cstdlib>

#include "core/atomic_file.h"
#include "fuzz/fuzz_support.h"
#include "navigation/topological_map.h"

using robotd::navigation::TopologicalMap;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  robotd::fuzz::QuietLogs();
  const auto input = robotd::fuzz::SplitContainerInput(data, size, {TopologicalMap::kFormatVersion});
  const auto path = robotd::fuzz::ScratchFile(
      "map.bin", robotd::fuzz::Container("RBDTOMAP", input.version, input.payload, input.break_crc));
  try {
    TopologicalMap map = TopologicalMap::Load(path);
    const auto again_path = robotd::fuzz::ScratchDir() / "map-again.bin";
    TopologicalMap clean;
    for (const auto& node : map.nodes()) clean.AddNode(node, false);
    for (const auto& edge : map.edges()) clean.Link(edge.from, edge.to, edge.length_m, edge.traversable);
    clean.Save(again_path);
    const TopologicalMap again = TopologicalMap::Load(again_path);
    if (again.nodes().size() != map.nodes().size() || again.edges().size() != map.edges().size() ||
        !again.damage().empty()) {
      std::abort();
    }
  } catch (const robotd::FileError&) {
  }
  return 0;
}
