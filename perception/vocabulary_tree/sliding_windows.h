#pragma once
// The grid of windows of the sliding-window detector (thesis 6.2, "Detection with Sliding
// Windows"): rectangles whose corners lie on a grid of step s and whose sides run from the
// minimum to the maximum in steps of s. The thesis chose s = 20 px and sides 140-220 px because
// about 80% of the annotated objects have sides under 220 px (Figure 6.5).
//
// Windows may touch the right and bottom image borders: 9600 windows on 640 x 480. The thesis
// counts 8625 = 115 x 75 for the same settings, i.e. it left out the windows that end on the
// last grid line.
#include <opencv2/core.hpp>
#include <vector>

namespace robotd::perception {

struct SlidingWindowOptions {
  int step_px = 20;       // grid step, also the increment of the sides; thesis 6.2
  int min_side_px = 140;  // thesis 6.2
  int max_side_px = 220;  // thesis 6.2 (80% of object boxes, Figure 6.5)

  // Throws std::invalid_argument naming the field when step < 1, min > max, min < step or a
  // side is not a multiple of the step (windows must sit on the integral-image grid).
  void Check() const;
};

// Every window, widths and heights independently (rectangles), row-major by position.
std::vector<cv::Rect> SlidingWindows(cv::Size image_size, const SlidingWindowOptions& options);

}  // namespace robotd::perception
