#pragma once
// A clock whose time moves only when someone sleeps on it or a test advances it: rate and timeout
// tests become exact and run as fast as the CPU allows. Thread-safe.
#include <mutex>

#include "core/clock.h"

namespace robotd::test_support {

class SteppingClock final : public Clock {
 public:
  Seconds Now() const override {
    std::lock_guard lock(mutex_);
    return now_;
  }
  void SleepFor(Seconds duration) const override { Advance(duration); }
  Seconds ToRealTime(Seconds) const override { return Seconds(0); }
  void Advance(Seconds duration) const {
    std::lock_guard lock(mutex_);
    if (duration.count() > 0) now_ += duration;
  }
  void Advance(double seconds) const { Advance(Seconds(seconds)); }

 private:
  mutable std::mutex mutex_;
  mutable Seconds now_{0};
};

}  // namespace robotd::test_support
