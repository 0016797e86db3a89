#pragma once
// CPU time of the calling thread, for per-stage timings that a busy machine does not inflate
// (panorama stages, the scheduler's method selector).
#include <ctime>

namespace robotd {

inline double ThreadCpuMs() {
  timespec now{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &now);
  return static_cast<double>(now.tv_sec) * 1e3 + static_cast<double>(now.tv_nsec) * 1e-6;
}

}  // namespace robotd
