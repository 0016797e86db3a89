#pragma once
// CPU time of the calling thread, for per-stage timings that a busy machine does not inflate.
#include <ctime>

namespace robotd::navigation::internal {

inline double ThreadCpuMs() {
  timespec now{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &now);
  return now.tv_sec * 1e3 + now.tv_nsec * 1e-6;
}

}  // namespace robotd::navigation::internal
