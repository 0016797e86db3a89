#pragma once
// Cooperative cancellation of a long computation on a thread that must stop promptly (the model
// thread's first-start build when the daemon shuts down): the caller passes a predicate that
// turns true when the work should end, and the work checks it between its parts. A cancelled
// computation throws Cancelled and leaves nothing half-written behind (files are only written
// after the work finished, atomically).
#include <functional>
#include <stdexcept>
#include <string>

namespace robotd {

// True when the work should end. An empty predicate never cancels.
using StopRequested = std::function<bool()>;

class Cancelled : public std::runtime_error {
 public:
  explicit Cancelled(const std::string& what) : std::runtime_error(what + ": cancelled") {}
};

// Throws Cancelled("<where>: cancelled") when `stop` says so.
inline void ThrowIfCancelled(const StopRequested& stop, const std::string& where) {
  if (stop && stop()) throw Cancelled(where);
}

}  // namespace robotd
