#include "navigation/localization_map.h"

#include <exception>

#include "core/logging.h"

namespace robotd::navigation {

std::vector<MapPlace> MapPlacesOf(const TopologicalMap& map) {
  std::vector<MapPlace> places;
  places.reserve(map.nodes().size());
  for (const MapNode& node : map.nodes()) places.push_back({node.name, node.signature});
  return places;
}

std::filesystem::path PlaceVocabularyTreeFile(const std::filesystem::path& map_file) {
  return std::filesystem::path(map_file.string() + ".vtree");
}

std::filesystem::path PlaceVocabularyDatabaseFile(const std::filesystem::path& map_file) {
  return std::filesystem::path(map_file.string() + ".vtdb");
}

void SavePlaceVocabulary(const perception::VocabularyDatabase& vocabulary,
                         const std::filesystem::path& map_file) {
  vocabulary.tree().Write(PlaceVocabularyTreeFile(map_file));
  vocabulary.Write(PlaceVocabularyDatabaseFile(map_file));
}

std::shared_ptr<const perception::VocabularyDatabase> LoadPlaceVocabulary(
    const std::filesystem::path& map_file, std::string* problem) {
  const auto tree_file = PlaceVocabularyTreeFile(map_file);
  const auto database_file = PlaceVocabularyDatabaseFile(map_file);
  auto report = [&](const std::string& why) -> std::shared_ptr<const perception::VocabularyDatabase> {
    if (problem) *problem = why;
    Logger("navigation")->warn("localization: {}", why);
    return nullptr;
  };
  if (!std::filesystem::exists(tree_file) || !std::filesystem::exists(database_file)) {
    return report("no vocabulary tree beside the map (" + tree_file.string() + ")");
  }
  try {
    auto tree =
        std::make_shared<const perception::VocabularyTree>(perception::VocabularyTree::Read(tree_file));
    return std::make_shared<const perception::VocabularyDatabase>(
        perception::VocabularyDatabase::Read(database_file, std::move(tree)));
  } catch (const std::exception& e) {
    return report(std::string("unusable vocabulary: ") + e.what());
  }
}

}  // namespace robotd::navigation
