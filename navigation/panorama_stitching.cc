#include "navigation/panorama_stitching.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "core/thread_cpu_time.h"

namespace robotd::navigation {

namespace panorama_stitching_cc {

// Mean grey level of `image` where `mask` is set.
double MeanLevel(const cv::Mat& image, const cv::Mat& mask) {
  const cv::Scalar mean = cv::mean(image, mask);
  double sum = 0;
  for (int c = 0; c < image.channels(); ++c) sum += mean[c];
  return sum / image.channels();
}

}  // namespace panorama_stitching_cc

using namespace panorama_stitching_cc;

void PanoramaStitchingOptions::Check() const {
  if (height_px < 0 || height_px > 4096) {
    throw std::invalid_argument("PanoramaStitchingOptions.height_px: must be in [0, 4096], got " +
                                std::to_string(height_px));
  }
}

StitchedPanorama StitchPanorama(const Panorama& panorama, const PanoramaStitchingOptions& options) {
  options.Check();
  const double start = ThreadCpuMs();
  const size_t n = panorama.projected.size();
  if (n == 0 || panorama.placements.size() != n)
    throw std::invalid_argument("StitchPanorama: no placed shots");
  const double f = panorama.focal_length_px;
  const int shot_rows = panorama.projected[0].image.rows;

  // Canvas: columns advance clockwise (to the right) from the left bearing.
  StitchedPanorama result;
  double left = -1e9, right = 1e9, min_y = 0, max_y = 0;
  for (size_t i = 0; i < n; ++i) {
    const ProjectedShot& shot = panorama.projected[i];
    left = std::max(left, panorama.placements[i].bearing_rad + shot.center_x_px / f);
    right =
        std::min(right, panorama.placements[i].bearing_rad - (shot.image.cols - 1 - shot.center_x_px) / f);
    min_y = std::min(min_y, panorama.placements[i].offset_y_px);
    max_y = std::max(max_y, panorama.placements[i].offset_y_px);
  }
  const bool wraps = panorama.closes_circle;
  result.left_bearing_rad = wraps ? M_PI : left;
  const int width = wraps ? static_cast<int>(std::lround(2 * M_PI * f))
                          : static_cast<int>(std::lround((left - right) * f)) + 1;
  const int height = shot_rows + static_cast<int>(std::ceil(max_y - min_y));

  // Gains: chained ratios of the mean levels on each overlap, normalized to a mean gain of 1.
  result.gains.assign(n, 1.0);
  if (options.gain_compensation) {
    for (size_t i = 1; i < n; ++i) {
      const ShotRegistration& r = panorama.registrations[i - 1];
      const ProjectedShot& a = panorama.projected[i - 1];
      const ProjectedShot& b = panorama.projected[i];
      const int shift = static_cast<int>(std::lround(r.tx_px));
      const int shift_y = static_cast<int>(std::lround(r.ty_px));
      // Overlap in b's pixels: b(x, y) = a(x - shift, y - shift_y).
      const cv::Rect in_b =
          cv::Rect(0, 0, b.image.cols, b.image.rows) & cv::Rect(shift, shift_y, a.image.cols, a.image.rows);
      double ratio = 1;
      if (in_b.area() > 0) {
        const cv::Rect in_a = in_b - cv::Point(shift, shift_y);
        cv::Mat both = a.mask(in_a) & b.mask(in_b);
        if (cv::countNonZero(both) > 100) {
          const double level_a = MeanLevel(a.image(in_a), both);
          const double level_b = MeanLevel(b.image(in_b), both);
          if (level_a > 1 && level_b > 1) ratio = level_a / level_b;
        }
      }
      result.gains[i] = result.gains[i - 1] * std::clamp(ratio, 0.5, 2.0);
    }
    double mean_gain = 0;
    for (double g : result.gains) mean_gain += g;
    mean_gain /= static_cast<double>(n);
    for (double& g : result.gains) g /= mean_gain;
  }

  // Linear blending: each shot weighs by its distance to its own left/right border (a ramp
  // across every overlap). Two passes over the shots' pixels: the weight sums (16 bits: at most
  // a few shots of a few hundred columns meet), then each shot adds its normalized share straight
  // into the 8-bit output (at most one grey level of rounding per contribution). No full-size
  // float buffers: on this machine the page faults of fresh buffers cost more than the arithmetic.
  const int channels = panorama.projected[0].image.channels();
  for (const ProjectedShot& shot : panorama.projected) {
    if (shot.image.depth() != CV_8U || shot.image.channels() != channels) {
      throw std::invalid_argument("StitchPanorama: shots must be 8-bit with the same channels");
    }
  }
  // Calls visit(shot, row, x, column, weight) for every valid pixel of every shot.
  auto for_each_pixel = [&](auto&& visit) {
    for (size_t i = 0; i < n; ++i) {
      const ProjectedShot& shot = panorama.projected[i];
      const double column0 =
          (result.left_bearing_rad - panorama.placements[i].bearing_rad) * f - shot.center_x_px;
      const int x0 = static_cast<int>(std::lround(column0));
      const int y0 = static_cast<int>(std::lround(panorama.placements[i].offset_y_px - min_y));
      for (int y = 0; y < shot.image.rows; ++y) {
        const int row = y + y0;
        if (row < 0 || row >= height) continue;
        const uchar* inside = shot.mask.ptr<uchar>(y);
        for (int x = 0; x < shot.image.cols; ++x) {
          if (inside[x] == 0) continue;
          int column = x0 + x;
          if (wraps) {
            column %= width;
            if (column < 0) column += width;
          } else if (column < 0 || column >= width) {
            continue;
          }
          visit(i, y, x, row, column, std::min(x + 1, shot.image.cols - x));
        }
      }
    }
  };
  cv::Mat weight_sum(height, width, CV_16U, cv::Scalar(0));
  for_each_pixel([&](size_t, int, int, int row, int column, int weight) {
    uint16_t& total = weight_sum.at<uint16_t>(row, column);
    total = static_cast<uint16_t>(std::min(65535, total + weight));
  });
  result.image = cv::Mat(height, width, panorama.projected[0].image.type(), cv::Scalar::all(0));
  for_each_pixel([&](size_t i, int y, int x, int row, int column, int weight) {
    const float share = static_cast<float>(result.gains[i]) * weight / weight_sum.at<uint16_t>(row, column);
    const uchar* pixel = panorama.projected[i].image.ptr<uchar>(y) + x * channels;
    uchar* out = result.image.ptr<uchar>(row) + column * channels;
    for (int c = 0; c < channels; ++c) out[c] = cv::saturate_cast<uchar>(out[c] + share * pixel[c]);
  });
  result.focal_length_px = f;
  if (options.height_px > 0 && options.height_px != result.image.rows) {
    const double scale = static_cast<double>(options.height_px) / result.image.rows;
    cv::resize(result.image, result.image, cv::Size(), scale, scale, cv::INTER_AREA);
    result.focal_length_px = f * scale;
  }
  result.cpu_ms = ThreadCpuMs() - start;
  return result;
}

std::string PanoramaThumbnail(const cv::Mat& image, int width_px, int jpeg_quality) {
  if (image.empty()) throw std::invalid_argument("PanoramaThumbnail: empty image");
  if (width_px < 8) throw std::invalid_argument("PanoramaThumbnail: width must be >= 8");
  cv::Mat small;
  const double scale = static_cast<double>(width_px) / image.cols;
  cv::resize(image, small, cv::Size(width_px, std::max(1, static_cast<int>(std::lround(image.rows * scale)))),
             0, 0, cv::INTER_AREA);
  std::vector<uchar> bytes;
  if (!cv::imencode(".jpg", small, bytes, {cv::IMWRITE_JPEG_QUALITY, jpeg_quality})) {
    throw std::runtime_error("PanoramaThumbnail: JPEG encoding failed");
  }
  return std::string(bytes.begin(), bytes.end());
}

}  // namespace robotd::navigation
