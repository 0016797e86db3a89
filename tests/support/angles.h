#pragma once
// Degrees at the tests' edge: the code works in radians, the tests state angles as people do.
#include <numbers>

namespace robotd::test_support {

inline constexpr double kDeg = std::numbers::pi / 180.0;  // one degree in radians

}  // namespace robotd::test_support
