#pragma once
// The daemon's global localizer (thesis ch. 3.2-3.4) over the map in the MapStore: built on first
// use and again whenever the map changed (nodes added, replaced, removed), with the map's
// vocabulary tree read from beside the map file. A missing or stale tree (nodes added since it
// was trained) is retrained on the nodes and written back atomically, so only the first
// localization after a change pays for it; until then the search is exhaustive. Thread-safe:
// goals call it from their worker threads.
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "daemon/map_store.h"
#include "navigation/localization.h"

namespace robotd {

class LocalizationService {
 public:
  LocalizationService(MapStore& map, navigation::LocalizerOptions options);

  // The localizer of the current map. `notes` (if given) receives what was done or found (a
  // retrained vocabulary, a corrupt node). Throws GoalFailure `map_error` when the map file is
  // unreadable and `no_map` when it has no node.
  std::shared_ptr<const navigation::Localizer> Current(std::vector<std::string>* notes = nullptr);

  const navigation::LocalizerOptions& options() const { return options_; }

 private:
  MapStore& map_;
  const navigation::LocalizerOptions options_;
  std::mutex mutex_;
  std::shared_ptr<const navigation::Localizer> localizer_;  // guarded by mutex_
  uint64_t revision_ = 0;                                  // of the map localizer_ was built from
};

// The localization result as the `localize` command and goal events report it.
nlohmann::json LocalizationJson(const navigation::LocalizationResult& result);

}  // namespace robotd
