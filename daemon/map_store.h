#pragma once
// The daemon's topological map: loaded from the data directory at start-up, shared by the map
// commands, the panorama goals that add nodes and the go-to-node goals that read it. A change is
// applied to a copy, written atomically (navigation::TopologicalMap::Save) and only then made
// current, so a failed write leaves both the file and the map in memory as they were. A file that
// cannot be read at all (not a map, another version) is never overwritten: changes are refused
// until it is repaired or moved away. Thread-safe.
#include <filesystem>
#include <functional>
#include <mutex>
#include <optional>
#include <string>

#include "navigation/topological_map.h"

namespace robotd {

class MapUnavailable : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class MapStore {
 public:
  explicit MapStore(std::filesystem::path path) : path_(std::move(path)) {}

  // Reads the file (a missing file is an empty map). Damaged nodes are logged and skipped (the
  // map keeps the damaged file aside on its next save); an unreadable file is logged and kept.
  void Load();

  // Runs `read` on the current map under the lock.
  template <typename Reader>
  auto Read(Reader&& read) const {
    std::lock_guard lock(mutex_);
    return read(static_cast<const navigation::TopologicalMap&>(map_));
  }
  // Applies `change` to a copy of the map, saves the copy, then makes it current. Throws
  // MapUnavailable when the file could not be loaded, and whatever `change` or the save throws
  // (the map and the file are then unchanged).
  void Modify(const std::function<void(navigation::TopologicalMap&)>& change);

  const std::filesystem::path& path() const { return path_; }
  // Changes with every Load() and Modify(): what caches of the map (the localizer) compare.
  uint64_t revision() const;
  // Why the file could not be loaded, when it could not.
  std::optional<std::string> load_error() const;

 private:
  const std::filesystem::path path_;
  mutable std::mutex mutex_;
  navigation::TopologicalMap map_;       // guarded by mutex_
  std::optional<std::string> load_error_;  // guarded by mutex_
  uint64_t revision_ = 0;                  // guarded by mutex_
};

}  // namespace robotd
