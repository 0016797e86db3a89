#include "perception/features/sift_normalization.h"

#include <algorithm>
#include <cassert>
#include <cmath>

namespace robotd::perception {

namespace {

// Scales to unit L2 norm; returns false (leaving the values) for a zero vector.
bool ScaleToUnitLength(float* values, int length) {
  double squared = 0;
  for (int i = 0; i < length; ++i) squared += static_cast<double>(values[i]) * values[i];
  if (squared <= 0) return false;
  const float inverse = static_cast<float>(1.0 / std::sqrt(squared));
  for (int i = 0; i < length; ++i) values[i] *= inverse;
  return true;
}

}  // namespace

void NormalizeSiftDescriptor(float* values, int length, float clip_threshold) {
  assert(length > 0 && clip_threshold > 0);
  if (!ScaleToUnitLength(values, length)) return;
  for (int i = 0; i < length; ++i) values[i] = std::min(values[i], clip_threshold);
  ScaleToUnitLength(values, length);
}

void NormalizeSiftDescriptors(cv::Mat& descriptors, float clip_threshold) {
  assert(descriptors.type() == CV_32FC1);
  for (int row = 0; row < descriptors.rows; ++row) {
    NormalizeSiftDescriptor(descriptors.ptr<float>(row), descriptors.cols, clip_threshold);
  }
}

}  // namespace robotd::perception
