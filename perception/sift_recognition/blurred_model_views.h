#pragma once
// Motion-blurred copies of model images (issue 18). Blur is the weakest condition of thesis
// Table 5.5: DoG finds few of a sharp model's features in a frame smeared by the robot's or the
// pan-tilt unit's motion. Adding blurred views of each model to the database lets blurred frames
// match features that exist only in blurred images; the ratio test against other objects keeps
// several views of one object from cancelling each other (sift_recognizer.h).
#include <vector>

#include "perception/sift_recognition/object_database.h"

namespace robotd::perception {

struct BlurredViewOptions {
  // One extra view per model image and length: a linear motion blur of this many model pixels
  // (empty: none). The generated sequences blur frames by 9 px horizontally; objects appear at
  // about a third to a half of the 640 px model size, so 9 px in a frame is 18-27 model pixels.
  std::vector<double> lengths_px;
  double angle_rad = 0;  // direction of the motion; 0 = horizontal (a panning camera)
  void Check() const;
};

// A normalized line kernel of `length_px` at `angle_rad` (sub-pixel ends weighted), applied with
// reflected borders. `length_px` <= 1 returns a copy.
cv::Mat MotionBlur(const cv::Mat& image, double length_px, double angle_rad);

// The images followed by their blurred copies (same mask and box: the outline is unchanged).
std::vector<ModelImage> WithBlurredViews(const std::vector<ModelImage>& images,
                                         const BlurredViewOptions& options);

}  // namespace robotd::perception
