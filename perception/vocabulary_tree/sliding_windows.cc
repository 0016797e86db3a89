#include "perception/vocabulary_tree/sliding_windows.h"

#include <stdexcept>
#include <string>

namespace robotd::perception {

void ValidateSlidingWindowOptions(const SlidingWindowOptions& options) {
  auto fail = [](const std::string& what) { throw std::invalid_argument("sliding windows: " + what); };
  if (options.step_px < 1) fail("step_px must be >= 1 (got " + std::to_string(options.step_px) + ")");
  if (options.min_side_px < options.step_px) fail("min_side_px must be >= step_px");
  if (options.max_side_px < options.min_side_px) fail("max_side_px must be >= min_side_px");
  if (options.min_side_px % options.step_px != 0 || options.max_side_px % options.step_px != 0) {
    fail("min_side_px and max_side_px must be multiples of step_px (" + std::to_string(options.step_px) +
         ")");
  }
}

std::vector<cv::Rect> SlidingWindows(cv::Size image_size, const SlidingWindowOptions& options) {
  ValidateSlidingWindowOptions(options);
  std::vector<cv::Rect> windows;
  const int step = options.step_px;
  for (int height = options.min_side_px; height <= options.max_side_px; height += step) {
    for (int width = options.min_side_px; width <= options.max_side_px; width += step) {
      for (int y = 0; y + height <= image_size.height; y += step) {
        for (int x = 0; x + width <= image_size.width; x += step) windows.emplace_back(x, y, width, height);
      }
    }
  }
  return windows;
}

}  // namespace robotd::perception
