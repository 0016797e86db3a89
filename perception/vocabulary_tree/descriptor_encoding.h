#pragma once
// Byte encoding of unit-norm SIFT descriptors, as Lowe's reference implementation (and VLFeat)
// store them: byte = min(255, round(512 * value)). After clipping at 0.2 no entry exceeds about
// 0.5, so little is saturated; a tree on bytes keeps uint8 centres, 4x smaller than float ones.
#include <opencv2/core.hpp>

namespace robotd::perception {

// N x 128 CV_32F with entries in [0, 1] -> N x 128 CV_8U. CV_8U input is returned as is.
// Throws std::invalid_argument for any other type or width.
cv::Mat SiftDescriptorsToBytes(const cv::Mat& descriptors);

}  // namespace robotd::perception
