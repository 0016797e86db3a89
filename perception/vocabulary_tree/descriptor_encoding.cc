#include "perception/vocabulary_tree/descriptor_encoding.h"

#include <stdexcept>
#include <string>

namespace robotd::perception {

cv::Mat SiftDescriptorsToBytes(const cv::Mat& descriptors) {
  if (descriptors.empty()) return cv::Mat(0, 128, CV_8U);
  if (descriptors.cols != 128 || descriptors.channels() != 1 ||
      (descriptors.depth() != CV_8U && descriptors.depth() != CV_32F)) {
    throw std::invalid_argument("SiftDescriptorsToBytes: need N x 128 CV_32F or CV_8U (got " +
                                std::to_string(descriptors.rows) + " x " + std::to_string(descriptors.cols) +
                                ", type " + std::to_string(descriptors.type()) + ")");
  }
  if (descriptors.depth() == CV_8U) return descriptors;
  cv::Mat bytes;
  descriptors.convertTo(bytes, CV_8U, 512.0);  // rounds and saturates at 0 and 255
  return bytes;
}

}  // namespace robotd::perception
