#include "drivers/sim/panorama_view.h"

#include <cmath>
#include <opencv2/imgproc.hpp>
#include <stdexcept>
#include <string>
#include <vector>

namespace robotd::drivers::sim {

void PanoramaViewOptions::Check() const {
  auto fail = [](const std::string& what) { throw std::invalid_argument("PanoramaViewOptions." + what); };
  if (width_px < 64 || width_px > 16384)
    fail("width_px: must be in [64, 16384], got " + std::to_string(width_px));
  if (!(half_height_rad > 0.05 && half_height_rad < 1.4)) {
    fail("half_height_rad: must be in (0.05, 1.4), got " + std::to_string(half_height_rad));
  }
  if (shots < 4 || shots > 64) fail("shots: must be in [4, 64], got " + std::to_string(shots));
  if (!(supersampling >= 1 && supersampling <= 4)) {
    fail("supersampling: must be in [1, 4], got " + std::to_string(supersampling));
  }
}

cv::Mat RenderPanorama(const World& world, cv::Point3d optical_centre_m, double heading_rad,
                       const PanoramaViewOptions& options) {
  options.Check();
  const int width = options.width_px;
  const double focal = width / (2 * M_PI);  // cylinder: square pixels at the horizon
  const int height = 2 * static_cast<int>(std::ceil(focal * std::tan(options.half_height_rad)));
  const double sector = 2 * M_PI / options.shots;

  // Each shot covers its sector plus a border for the bilinear taps.
  RenderOptions shot = options.render;
  shot.focal_length_px = focal * options.supersampling;
  shot.width_px = 2 * static_cast<int>(std::ceil(shot.focal_length_px * std::tan(sector / 2))) + 6;
  shot.height_px = 2 * static_cast<int>(std::ceil(shot.focal_length_px * std::tan(options.half_height_rad) /
                                                  std::cos(sector / 2))) +
                   6;
  shot.principal_x_px = (shot.width_px - 1) / 2.0;
  shot.principal_y_px = (shot.height_px - 1) / 2.0;
  cv::Mat strip(shot.height_px, shot.width_px * options.shots, CV_8UC3);
  for (int k = 0; k < options.shots; ++k) {
    CameraPose pose;
    pose.position_m = optical_centre_m;
    pose.yaw_rad = heading_rad + k * sector;
    RenderView(world, pose, shot)
        .copyTo(strip(cv::Rect(k * shot.width_px, 0, shot.width_px, shot.height_px)));
  }

  // Resample: the cylinder pixel (u, v) is the ray at bearing b(u), height t(v) = tan(elevation);
  // in the nearest shot (yaw offset d) it lands at x = cx - f tan d, y = cy - f t / cos d.
  cv::Mat map_x(height, width, CV_32F), map_y(height, width, CV_32F);
  for (int u = 0; u < width; ++u) {
    const double bearing = (width / 2.0 - u) * 2 * M_PI / width;
    int k = static_cast<int>(std::lround(bearing / sector));
    const double offset = bearing - k * sector;
    k = ((k % options.shots) + options.shots) % options.shots;
    const double x = shot.principal_x_px - shot.focal_length_px * std::tan(offset) + k * shot.width_px;
    for (int v = 0; v < height; ++v) {
      const double t = (height / 2.0 - v) / focal;
      map_x.at<float>(v, u) = static_cast<float>(x);
      map_y.at<float>(v, u) =
          static_cast<float>(shot.principal_y_px - shot.focal_length_px * t / std::cos(offset));
    }
  }
  cv::Mat panorama;
  if (options.supersampling > 1) {
    // Low-pass before decimating so texture detail does not alias into spurious features.
    cv::GaussianBlur(strip, strip, cv::Size(0, 0), 0.5 * options.supersampling);
  }
  cv::remap(strip, panorama, map_x, map_y, cv::INTER_LINEAR, cv::BORDER_REPLICATE);
  return panorama;
}

}  // namespace robotd::drivers::sim
