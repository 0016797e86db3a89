#pragma once
// Unit conversions shared by every layer: radians inside the code, degrees at the user-facing
// edges (config, CLI, logs); Seconds (core/clock.h) inside, std::chrono's clocks at the OS edge.
#include <chrono>
#include <numbers>

namespace robotd {

inline constexpr double kDegree = std::numbers::pi / 180.0;  // one degree in radians

// A Seconds duration on std::chrono::steady_clock (for sleeps and condition-variable waits).
inline std::chrono::steady_clock::duration ToSteadyDuration(std::chrono::duration<double> seconds) {
  return std::chrono::duration_cast<std::chrono::steady_clock::duration>(seconds);
}

}  // namespace robotd
