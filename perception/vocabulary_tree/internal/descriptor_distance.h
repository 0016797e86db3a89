#pragma once
// Squared Euclidean distance between 128-D descriptors of mixed element types (uint8 or float).
// Sixteen independent partial sums let the compiler vectorize without -ffast-math (a single
// running sum is a reduction it may not reorder).
#include <cstdint>

namespace robotd::perception::internal {

inline constexpr int kDescriptorLength = 128;

template <typename A, typename B>
inline float SquaredDistance128(const A* a, const B* b) {
  constexpr int kLanes = 16;
  float lanes[kLanes] = {};
  for (int j = 0; j < kDescriptorLength; j += kLanes) {
    for (int l = 0; l < kLanes; ++l) {
      const float d = static_cast<float>(a[j + l]) - static_cast<float>(b[j + l]);
      lanes[l] += d * d;
    }
  }
  float sum = 0;
  for (int l = 0; l < kLanes; ++l) sum += lanes[l];
  return sum;
}

}  // namespace robotd::perception::internal
