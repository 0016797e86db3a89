#pragma once
// One clock for everything that needs time. Real hardware runs on the steady clock; the
// simulated world may run on a scaled clock (faster than real time in tests), and every mock
// driver of one world shares the same clock.
#include <chrono>
#include <memory>

namespace robotd {

using Seconds = std::chrono::duration<double>;

class Clock {
 public:
  virtual ~Clock() = default;
  // Time since this clock's epoch.
  virtual Seconds Now() const = 0;
  // Sleeps for `duration` of this clock's time.
  virtual void SleepFor(Seconds duration) const = 0;
  // Real seconds that `duration` of this clock's time takes (to bound waits on condition variables).
  virtual Seconds ToRealTime(Seconds duration) const = 0;
};

// Simulated seconds per real second: 1 is real time, 10 runs ten times faster.
std::shared_ptr<Clock> MakeSteadyClock();
std::shared_ptr<Clock> MakeScaledClock(double time_scale);

// Real milliseconds since `start` on the steady clock: what a computation took (stage timings,
// benchmarks), which is CPU work and not the robot's (possibly simulated) time above.
inline double MillisecondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace robotd
