#pragma once
// Random unit-length SIFT descriptors (seeded), for stored formats and matching in tests and in
// the fuzz corpus generator: what a map node or an object model holds, without an image.
#include <cstdint>
#include <opencv2/core.hpp>
#include <random>

#include "perception/features/feature.h"

namespace robotd::test_support {

inline cv::Mat RandomUnitDescriptors(int rows, uint64_t seed) {
  std::mt19937_64 random(seed);
  std::uniform_real_distribution<float> u(0, 0.2f);
  cv::Mat descriptors(rows, perception::kSiftDimensions, CV_32F);
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < descriptors.cols; ++c) descriptors.at<float>(r, c) = u(random);
    cv::normalize(descriptors.row(r), descriptors.row(r));
  }
  return descriptors;
}

}  // namespace robotd::test_support
