#pragma once
// Frame sequence numbers that count every frame a camera produced, the ones nobody grabbed
// included, so that consumers see drops as gaps (the scheduler's frames_dropped).
#include <algorithm>
#include <atomic>
#include <cstdint>
#include <optional>

namespace robotd::drivers {

class FrameSequence {
 public:
  // The number of the frame being delivered: `drained` newer-frame skips in the driver's queue,
  // and `driver_gap`, the frames the driver itself counted since the previous delivery (from its
  // sequence counter or timestamps), when it can tell.
  uint64_t Next(uint64_t drained, std::optional<uint64_t> driver_gap) {
    drained_.fetch_add(drained, std::memory_order_relaxed);
    uint64_t produced = drained + 1;
    if (!first_ && driver_gap) produced = std::max(produced, *driver_gap);
    first_ = false;
    return sequence_ += produced;
  }
  // After a (re)connect the driver's counters start again: the next gap is unknown.
  void Restart() { first_ = true; }
  // True until the first frame after Restart().
  bool first() const { return first_; }
  // Frames skipped to deliver the newest one, since start-up; any thread may read it.
  uint64_t drained() const { return drained_.load(std::memory_order_relaxed); }

 private:
  // Next and Restart: the grabbing thread only.
  bool first_ = true;
  uint64_t sequence_ = 0;
  std::atomic<uint64_t> drained_{0};
};

}  // namespace robotd::drivers
