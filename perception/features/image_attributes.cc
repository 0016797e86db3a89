#include "perception/features/image_attributes.h"

#include <array>
#include <cassert>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "core/options_check.h"
#include "perception/features/image_input.h"
#include "perception/features/internal/dog_detector.h"

namespace robotd::perception {

IntensityStatistics ComputeIntensityStatistics(const cv::Mat& gray8) {
  assert(gray8.type() == CV_8UC1 && !gray8.empty());
  std::array<uint64_t, 256> histogram{};
  for (int row = 0; row < gray8.rows; ++row) {
    const uint8_t* pixel = gray8.ptr<uint8_t>(row);
    for (int col = 0; col < gray8.cols; ++col) ++histogram[pixel[col]];
  }
  const double count = static_cast<double>(gray8.total());
  double sum = 0, squares = 0;
  for (int level = 0; level < 256; ++level) {
    sum += static_cast<double>(histogram[level]) * level;
    squares += static_cast<double>(histogram[level]) * level * level;
  }
  IntensityStatistics statistics;
  statistics.mean = sum / count;
  statistics.stddev = std::sqrt(std::max(0.0, squares / count - statistics.mean * statistics.mean));
  for (uint64_t occurrences : histogram) {
    if (occurrences == 0) continue;
    const double p = static_cast<double>(occurrences) / count;
    statistics.entropy_bits -= p * std::log2(p);
  }
  return statistics;
}

void ImageAttributeOptions::Check() const {
  OptionsCheck("ImageAttributeOptions").AtLeast("reduced_side_px", reduced_side_px, 1);
  dog.Check();
}

ImageAttributes ComputeImageAttributes(const cv::Mat& image, const ImageAttributeOptions& options) {
  options.Check();
  const cv::Mat gray = ToGray8(image, "ComputeImageAttributes");
  ImageAttributes attributes;
  attributes.full = ComputeIntensityStatistics(gray);
  cv::Mat reduced;
  cv::resize(gray, reduced, cv::Size(options.reduced_side_px, options.reduced_side_px), 0, 0, cv::INTER_AREA);
  attributes.reduced = ComputeIntensityStatistics(reduced);
  if (options.count_dog) attributes.dog_count = internal::CountDog(gray, options.dog);
  return attributes;
}

}  // namespace robotd::perception
