#include "daemon/localization_service.h"

#include <chrono>
#include <nlohmann/json.hpp>

#include "core/logging.h"
#include "core/units.h"
#include "daemon/goal_task.h"
#include "navigation/localization_map.h"

namespace robotd {

LocalizationService::LocalizationService(MapStore& map, navigation::LocalizerOptions options)
    : map_(map), options_(std::move(options)) {
  options_.Check();
}

std::shared_ptr<const navigation::Localizer> LocalizationService::Current(std::vector<std::string>* notes) {
  std::lock_guard lock(mutex_);
  if (auto error = map_.load_error()) throw GoalFailure("map_error", "the map cannot be read: " + *error);
  const uint64_t revision = map_.revision();
  if (localizer_ && revision == revision_) return localizer_;
  auto log = Logger("navigator");
  const auto started = std::chrono::steady_clock::now();
  std::vector<navigation::MapPlace> places =
      map_.Read([](const navigation::TopologicalMap& map) { return navigation::MapPlacesOf(map); });
  if (places.empty()) {
    throw GoalFailure("no_map", "the map " + map_.path().string() +
                                    " has no node yet (build one with map.add_node); the robot cannot localize");
  }
  std::string problem;
  auto vocabulary = navigation::LoadPlaceVocabulary(map_.path(), &problem);
  auto localizer = std::make_shared<navigation::Localizer>(std::move(places), std::move(vocabulary), options_);
  for (const std::string& warning : localizer->construction_warnings()) {
    log->warn("localization: {}", warning);
    if (notes) notes->push_back(warning);
  }
  if (!localizer->vocabulary_current()) {
    const std::string why = problem.empty() ? localizer->VocabularyProblem() : problem;
    localizer->RebuildVocabulary();
    try {
      navigation::SavePlaceVocabulary(*localizer->vocabulary(), map_.path());
    } catch (const std::exception& error) {
      log->warn("localization: the retrained vocabulary tree could not be saved: {}", error.what());
    }
    const std::string note = "vocabulary tree retrained on " + std::to_string(localizer->nodes().size()) +
                             " nodes (" + why + ")";
    log->info("localization: {}", note);
    if (notes) notes->push_back(note);
  }
  log->info("localization: {} nodes ready in {:.2f} s", localizer->nodes().size(),
            std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count());
  localizer_ = std::move(localizer);
  revision_ = revision;
  return localizer_;
}

nlohmann::json LocalizationJson(const navigation::LocalizationResult& result) {
  nlohmann::json json{{"localized", result.localized},
                      {"confidence", result.confidence},
                      {"inliers", result.inliers},
                      {"runner_up_inliers", result.runner_up_inliers},
                      {"reranked", result.reranked},
                      {"verified", result.verified.size()},
                      {"timings",
                       {{"reranking_s", result.timings.reranking_s},
                        {"matching_s", result.timings.matching_s},
                        {"verification_s", result.timings.verification_s},
                        {"total_s", result.timings.total_s}}}};
  json["node"] = result.localized ? nlohmann::json(result.node_name) : nlohmann::json(nullptr);
  json["runner_up"] = result.runner_up >= 0 ? nlohmann::json(result.runner_up_name) : nlohmann::json(nullptr);
  if (result.localized) {
    json["yaw_deg"] = result.yaw_rad / kDegree;
    json["translation_direction_deg"] = result.translation_direction_rad / kDegree;
  }
  if (!result.warnings.empty()) json["warnings"] = result.warnings;
  return json;
}

}  // namespace robotd
