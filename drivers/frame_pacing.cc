#include "drivers/frame_pacing.h"

#include <algorithm>
#include <cmath>

namespace robotd::drivers {

std::optional<uint64_t> AwaitDueFrame(const Clock& clock, std::unique_lock<std::mutex>& lock, Seconds start,
                                      Seconds period, uint64_t min_index, Seconds timeout) {
  const Seconds now = clock.Now();
  // The epsilon keeps a frame due "now" from rounding down to the previous one.
  const double elapsed_periods = std::floor((now - start) / period + 1e-9);
  const uint64_t index = std::max(min_index, static_cast<uint64_t>(std::max(0.0, elapsed_periods)));
  const Seconds due = start + period * static_cast<double>(index);
  lock.unlock();
  if (due - now > timeout) {
    clock.SleepFor(timeout);
    lock.lock();
    return std::nullopt;
  }
  clock.SleepFor(due - now);
  lock.lock();
  return index;
}

}  // namespace robotd::drivers
