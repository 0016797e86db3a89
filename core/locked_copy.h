#pragma once
// One-line getters of what another thread writes: a copy taken under its mutex.
#include <mutex>

namespace robotd {

template <typename T, typename Mutex>
T LockedCopy(Mutex& mutex, const T& value) {
  std::lock_guard lock(mutex);
  return value;
}

// The same for a value that has to be computed under the mutex: `read` runs with it held.
template <typename Mutex, typename Read>
auto UnderLock(Mutex& mutex, Read&& read) {
  std::lock_guard lock(mutex);
  return read();
}

}  // namespace robotd
