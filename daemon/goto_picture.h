#pragma once
// The picture of a `goto` for people: the plan of the simulated world (walls and obstacles, when
// there is a simulation), the map's nodes and edges at their pose hints with the planned path
// highlighted, the path the robot truly drove (green) and the one its odometry believed (red).
#include <filesystem>
#include <string>
#include <vector>

#include "drivers/base.h"
#include "navigation/topological_map.h"

namespace robotd {
namespace drivers::sim {
class Simulation;
}

// Writes a PNG atomically; throws FileError naming the file when it cannot be written.
void WriteGotoPicture(const std::filesystem::path& path, const navigation::TopologicalMap& map,
                      const drivers::sim::Simulation* simulation, const std::vector<drivers::Pose2D>& true_path,
                      const std::vector<drivers::Pose2D>& odometry_path, const std::vector<std::string>& planned);

}  // namespace robotd
