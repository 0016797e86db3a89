#pragma once
// The pacing of the cameras that make their frames up (pattern, file replay): frame k is due at
// start + k * period; frames whose time passed while nobody grabbed are skipped, as a real
// camera's ring buffer does.
#include <cstdint>
#include <mutex>
#include <optional>

#include "core/clock.h"

namespace robotd::drivers {

// Sleeps on `clock` (with `lock` released) until the first frame with index >= `min_index` that
// is due now or later is due, and returns its index; nullopt when that is more than `timeout`
// away (after sleeping `timeout`). `lock` is held again on return.
std::optional<uint64_t> AwaitDueFrame(const Clock& clock, std::unique_lock<std::mutex>& lock, Seconds start,
                                      Seconds period, uint64_t min_index, Seconds timeout);

}  // namespace robotd::drivers
