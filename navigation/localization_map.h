#pragma once
// Localization against the topological map file (navigation/topological_map.h): the nodes as the
// Localizer sees them, and the map's vocabulary tree stored beside the map (thesis 3.4.1: trained
// on the map's own nodes). What the daemon's `localize` command needs besides the Localizer:
//   auto map = TopologicalMap::Load(file);
//   std::string problem;
//   Localizer localizer(MapPlacesOf(map), LoadPlaceVocabulary(file, &problem), options);
//   auto result = localizer.Localize(query);        // exhaustive + warning if stale or missing
//   if (!localizer.vocabulary_current()) {
//     localizer.RebuildVocabulary();
//     SavePlaceVocabulary(*localizer.vocabulary(), file);
//   }
// The query's heading in the map's odometry frame is the node's heading_rad + result.yaw_rad.
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "navigation/localization.h"
#include "navigation/topological_map.h"
#include "perception/vocabulary_tree/vocabulary_database.h"

namespace robotd::navigation {

// One MapPlace per node, in the map's order (the signatures share the map's descriptor rows).
std::vector<MapPlace> MapPlacesOf(const TopologicalMap& map);

// `<map file>.vtree` (the tree) and `<map file>.vtdb` (the nodes' documents), written atomically.
std::filesystem::path PlaceVocabularyTreeFile(const std::filesystem::path& map_file);
std::filesystem::path PlaceVocabularyDatabaseFile(const std::filesystem::path& map_file);
void SavePlaceVocabulary(const perception::VocabularyDatabase& vocabulary,
                         const std::filesystem::path& map_file);

// The stored vocabulary, or null when it is missing, corrupt or of another tree: `problem` (if
// not null) then says which file and why, and the Localizer verifies every node until it is
// rebuilt. Staleness (nodes added since) is the Localizer's check (VocabularyProblem()).
std::shared_ptr<const perception::VocabularyDatabase> LoadPlaceVocabulary(
    const std::filesystem::path& map_file, std::string* problem = nullptr);

}  // namespace robotd::navigation
