#include "perception/sift_recognition/blurred_model_views.h"

#include <cmath>
#include <opencv2/imgproc.hpp>
#include <stdexcept>
#include <string>

namespace robotd::perception {

void BlurredViewOptions::Check() const {
  for (double length : lengths_px)
    if (!(length > 1 && length <= 200))
      throw std::invalid_argument("BlurredViewOptions.lengths_px: each must be in (1, 200] pixels, got " +
                                  std::to_string(length));
  if (!std::isfinite(angle_rad)) throw std::invalid_argument("BlurredViewOptions.angle_rad: must be finite");
}

cv::Mat MotionBlur(const cv::Mat& image, double length_px, double angle_rad) {
  if (!(length_px > 1)) return image.clone();
  const int half = static_cast<int>(std::ceil(length_px / 2));
  const int side = 2 * half + 1;
  cv::Mat kernel = cv::Mat::zeros(side, side, CV_32F);
  // Sample the segment densely and splat bilinearly: a smooth kernel for any length and angle.
  const int samples = static_cast<int>(std::ceil(length_px * 8));
  const double dx = std::cos(angle_rad), dy = std::sin(angle_rad);
  for (int s = 0; s <= samples; ++s) {
    const double t = (static_cast<double>(s) / samples - 0.5) * (length_px - 1);
    const double x = half + t * dx, y = half + t * dy;
    const int x0 = static_cast<int>(std::floor(x)), y0 = static_cast<int>(std::floor(y));
    const double fx = x - x0, fy = y - y0;
    for (int j = 0; j < 2; ++j)
      for (int i = 0; i < 2; ++i) {
        const int xi = x0 + i, yj = y0 + j;
        if (xi < 0 || yj < 0 || xi >= side || yj >= side) continue;
        kernel.at<float>(yj, xi) += static_cast<float>((i ? fx : 1 - fx) * (j ? fy : 1 - fy));
      }
  }
  kernel /= cv::sum(kernel)[0];
  cv::Mat blurred;
  cv::filter2D(image, blurred, -1, kernel, cv::Point(-1, -1), 0, cv::BORDER_REFLECT);
  return blurred;
}

std::vector<ModelImage> WithBlurredViews(const std::vector<ModelImage>& images,
                                         const BlurredViewOptions& options) {
  options.Check();
  std::vector<ModelImage> result = images;
  for (double length : options.lengths_px)
    for (const ModelImage& image : images)
      result.push_back({MotionBlur(image.image, length, options.angle_rad), image.mask, image.box});
  return result;
}

}  // namespace robotd::perception
