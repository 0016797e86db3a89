#include "perception/features/image_input.h"

#include <opencv2/imgproc.hpp>

namespace robotd::perception {

cv::Mat ToGray8(const cv::Mat& image, std::string_view where) {
  const std::string prefix = std::string(where) + ": ";
  if (image.empty()) throw InvalidImageError(prefix + "image is empty");
  if (image.dims != 2) throw InvalidImageError(prefix + "image must be two-dimensional");
  if (image.depth() != CV_8U) {
    throw InvalidImageError(prefix + "image must be 8-bit (CV_8U), got depth " +
                            std::to_string(image.depth()) + " (" + cv::typeToString(image.type()) + ")");
  }
  if (image.cols < kMinImageSide || image.rows < kMinImageSide) {
    throw InvalidImageError(prefix + "image is " + std::to_string(image.cols) + "x" +
                            std::to_string(image.rows) + " pixels; at least " +
                            std::to_string(kMinImageSide) + "x" + std::to_string(kMinImageSide) +
                            " is required");
  }
  switch (image.channels()) {
    case 1:
      return image;
    case 3: {
      cv::Mat gray;
      cv::cvtColor(image, gray, cv::COLOR_BGR2GRAY);
      return gray;
    }
    case 4: {
      cv::Mat gray;
      cv::cvtColor(image, gray, cv::COLOR_BGRA2GRAY);
      return gray;
    }
    default:
      throw InvalidImageError(prefix + "image must have 1, 3 or 4 channels, got " +
                              std::to_string(image.channels()));
  }
}

}  // namespace robotd::perception
