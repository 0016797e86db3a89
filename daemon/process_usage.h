#pragma once
// What the daemon process costs the laptop, from /proc/self: CPU time so far and resident memory.
#include <optional>

namespace robotd {

struct ProcessUsage {
  double cpu_s = 0;        // user + system time of every thread since the process started
  double resident_mb = 0;  // resident set size, MiB
};

// Nullopt where /proc is not readable.
std::optional<ProcessUsage> ReadProcessUsage();

}  // namespace robotd
