#include "drivers/sim/camera_effects.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <opencv2/imgproc.hpp>

namespace robotd::drivers::sim {

CameraEffects::CameraEffects(cv::Size frame_size, uint64_t seed) : frame_size_(frame_size), rng_(seed) {}

void CameraEffects::MakeField(double sigma_dn) {
  // Bigger than a frame so that random offsets give many different noise images.
  const cv::Size size(frame_size_.width + 256, frame_size_.height + 256);
  cv::Mat noise(size, CV_16SC3);
  rng_.fill(noise, cv::RNG::NORMAL, 0, sigma_dn);
  noise.convertTo(positive_, CV_8UC3);  // saturates negatives to 0
  cv::Mat flipped = -noise;
  flipped.convertTo(negative_, CV_8UC3);
  field_sigma_ = sigma_dn;
}

void CameraEffects::AddNoise(cv::Mat& image, double sigma_dn) {
  if (!(sigma_dn > 0)) return;
  if (image.type() != CV_8UC3) throw std::invalid_argument("AddNoise: expects CV_8UC3");
  if (image.cols > frame_size_.width || image.rows > frame_size_.height) {
    frame_size_ = cv::Size(std::max(frame_size_.width, image.cols), std::max(frame_size_.height, image.rows));
    field_sigma_ = -1;
  }
  if (sigma_dn != field_sigma_) MakeField(sigma_dn);
  const int x = rng_.uniform(0, positive_.cols - image.cols + 1);
  const int y = rng_.uniform(0, positive_.rows - image.rows + 1);
  const cv::Rect window(x, y, image.cols, image.rows);
  cv::add(image, positive_(window), image);
  cv::subtract(image, negative_(window), image);
}

void ApplyMotionBlur(cv::Mat& image, cv::Point2d motion_px) {
  const double length = std::hypot(motion_px.x, motion_px.y);
  if (length < 0.5) return;
  // A line kernel from -motion/2 to +motion/2, drawn with sub-pixel (bilinear) weights.
  const int half_x = static_cast<int>(std::ceil(std::abs(motion_px.x) / 2)) + 1;
  const int half_y = static_cast<int>(std::ceil(std::abs(motion_px.y) / 2)) + 1;
  cv::Mat kernel = cv::Mat::zeros(2 * half_y + 1, 2 * half_x + 1, CV_32F);
  const int samples = static_cast<int>(std::ceil(length * 4)) + 1;
  for (int i = 0; i < samples; ++i) {
    const double f = samples == 1 ? 0.5 : static_cast<double>(i) / (samples - 1);
    const double x = half_x + (f - 0.5) * motion_px.x, y = half_y + (f - 0.5) * motion_px.y;
    const int x0 = static_cast<int>(std::floor(x)), y0 = static_cast<int>(std::floor(y));
    const float fx = static_cast<float>(x - x0), fy = static_cast<float>(y - y0);
    kernel.at<float>(y0, x0) += (1 - fx) * (1 - fy);
    kernel.at<float>(y0, x0 + 1) += fx * (1 - fy);
    kernel.at<float>(y0 + 1, x0) += (1 - fx) * fy;
    kernel.at<float>(y0 + 1, x0 + 1) += fx * fy;
  }
  kernel /= cv::sum(kernel)[0];
  cv::filter2D(image, image, -1, kernel, cv::Point(-1, -1), 0, cv::BORDER_REPLICATE);
}

cv::Point2d ImageMotionPx(const CameraPose& start, const CameraPose& end, double depth_m, const RenderOptions& options) {
  const double cy = std::cos(start.yaw_rad), sy = std::sin(start.yaw_rad);
  const double ct = std::cos(start.tilt_rad), st = std::sin(start.tilt_rad);
  const double depth = std::isfinite(depth_m) ? std::max(depth_m, 0.05) : 1e3;
  const cv::Point3d point = start.position_m + cv::Point3d(ct * cy, ct * sy, st) * depth;
  cv::Point2d before, after;
  if (!ProjectPoint(start, options, point, &before) || !ProjectPoint(end, options, point, &after)) return {0, 0};
  return after - before;
}

}  // namespace robotd::drivers::sim
