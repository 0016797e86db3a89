#pragma once
// Validation and conversion of images handed to the feature code. Bad input is an expected
// failure (a frame from a broken camera, a wrong file), so it raises InvalidImageError with a
// message naming the function and the problem rather than crashing inside OpenCV or VLFeat.
#include <opencv2/core.hpp>
#include <stdexcept>
#include <string>
#include <string_view>

namespace robotd::perception {

class InvalidImageError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

// Smallest accepted image side, pixels: below this the scale spaces have no usable octave and
// the 10x10 reduction of the image attributes would upsample.
inline constexpr int kMinImageSide = 16;

// Accepts CV_8UC1 (grey), CV_8UC3 (BGR) and CV_8UC4 (BGRA); returns a CV_8UC1 grey image
// (sharing data when the input is already grey). Throws InvalidImageError naming `where` when the
// image is empty, of another depth or channel count, or smaller than kMinImageSide.
cv::Mat ToGray8(const cv::Mat& image, std::string_view where);

}  // namespace robotd::perception
