#pragma once
// What a real camera adds to the ideal rendered image: sensor noise and motion blur while the
// base or the PTU moves during the exposure. (Exposure time, gain and lighting scale the
// rendered brightness directly: RenderOptions::brightness.)
#include <cstdint>

#include <opencv2/core.hpp>

#include "drivers/sim/renderer.h"

namespace robotd::drivers::sim {

class CameraEffects {
 public:
  // `seed` makes the noise repeatable. Not thread-safe: one per camera.
  CameraEffects(cv::Size frame_size, uint64_t seed);
  // Adds zero-mean Gaussian noise of `sigma_dn` grey levels to every channel (saturating). The
  // noise comes from a precomputed field read at a random offset each frame (cheap, and
  // different at every pixel from one frame to the next).
  void AddNoise(cv::Mat& image, double sigma_dn);

 private:
  void MakeField(double sigma_dn);
  cv::Size frame_size_;
  cv::RNG rng_;
  double field_sigma_ = -1;
  cv::Mat positive_, negative_;  // CV_8UC3 halves of the noise field, so adding it saturates in one pass each
};

// Averages the image along `motion_px` (the displacement of the scene in the image during the
// exposure), as a box-shaped exposure would; does nothing below half a pixel.
void ApplyMotionBlur(cv::Mat& image, cv::Point2d motion_px);

// Where the scene point at `depth_m` in front of the optical centre at the start of the
// exposure moves in the image by its end: the blur vector of the image centre (rotation is exact
// for the whole image; translation is exact at that depth).
cv::Point2d ImageMotionPx(const CameraPose& start, const CameraPose& end, double depth_m, const RenderOptions& options);

}  // namespace robotd::drivers::sim
