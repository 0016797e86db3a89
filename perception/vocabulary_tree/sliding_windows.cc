#include "perception/vocabulary_tree/sliding_windows.h"

#include <string>

#include "core/options_check.h"

namespace robotd::perception {

void SlidingWindowOptions::Check() const {
  const OptionsCheck check("SlidingWindowOptions");
  check.AtLeast("step_px", step_px, 1)
      .AtLeast("min_side_px", min_side_px, step_px)
      .AtLeast("max_side_px", max_side_px, min_side_px)
      .That(min_side_px % step_px == 0, "min_side_px",
            "must be a multiple of step_px (" + std::to_string(step_px) + "), got " +
                std::to_string(min_side_px))
      .That(max_side_px % step_px == 0, "max_side_px",
            "must be a multiple of step_px (" + std::to_string(step_px) + "), got " +
                std::to_string(max_side_px));
}

std::vector<cv::Rect> SlidingWindows(cv::Size image_size, const SlidingWindowOptions& options) {
  options.Check();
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
