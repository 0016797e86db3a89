#pragma once
// The normalization that makes a SIFT vector robust to illumination (thesis 2.4.2, Lowe 2004):
// scale to unit length (affine intensity changes), clip every entry at a threshold (0.2; large
// gradient magnitudes from saturation or non-planar reflectance) and scale to unit length again.
#include <opencv2/core.hpp>

namespace robotd::perception {

// Normalizes one row in place. A zero vector (a perfectly flat patch) stays zero.
void NormalizeSiftDescriptor(float* values, int length, float clip_threshold = 0.2f);

// Normalizes every row of a CV_32F matrix in place.
void NormalizeSiftDescriptors(cv::Mat& descriptors, float clip_threshold = 0.2f);

}  // namespace robotd::perception
