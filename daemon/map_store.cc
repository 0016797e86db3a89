#include "daemon/map_store.h"

#include "core/atomic_file.h"
#include "core/logging.h"

namespace robotd {

void MapStore::Load() {
  auto log = Logger("navigator");
  std::lock_guard lock(mutex_);
  ++revision_;
  try {
    map_ = navigation::TopologicalMap::LoadIfExists(path_);
    load_error_.reset();
    for (const navigation::MapDamage& damage : map_.damage()) {
      log->error("map {}: {}{}; skipped (the damaged file is kept aside before the map is next written)",
                 path_.string(), damage.node.empty() ? "" : "node \"" + damage.node + "\": ", damage.reason);
    }
    if (!map_.nodes().empty()) {
      log->info("map {}: {} nodes, {} edges", path_.string(), map_.nodes().size(), map_.edges().size());
    }
  } catch (const std::exception& error) {
    map_ = navigation::TopologicalMap();
    load_error_ = error.what();
    log->error("map {} cannot be loaded, and will not be overwritten: {}", path_.string(), error.what());
  }
}

void MapStore::Modify(const std::function<void(navigation::TopologicalMap&)>& change) {
  std::lock_guard lock(mutex_);
  if (load_error_) {
    throw MapUnavailable("the map file " + path_.string() + " could not be loaded (" + *load_error_ +
                         "); repair or move it away, then restart the daemon");
  }
  navigation::TopologicalMap copy = map_;
  change(copy);
  copy.Save(path_);
  map_ = std::move(copy);
  ++revision_;
}

uint64_t MapStore::revision() const {
  std::lock_guard lock(mutex_);
  return revision_;
}

std::optional<std::string> MapStore::load_error() const {
  std::lock_guard lock(mutex_);
  return load_error_;
}

}  // namespace robotd
