#include "perception/vocabulary_tree/floodcanny.h"

#include <opencv2/imgproc.hpp>
#include <stdexcept>
#include <string>

#include "core/options_check.h"

namespace robotd::perception {

void FloodCannyOptions::Check() const {
  const OptionsCheck check("FloodCannyOptions");
  check.AtLeast("blur_sigma_px", blur_sigma_px, 0)
      .AtLeast("canny_low", canny_low, 0)
      .AtLeast("canny_high", canny_high, canny_low)
      .AtLeast("edge_dilation_px", edge_dilation_px, 0)
      .AtLeast("min_region_area_px", min_region_area_px, 1)
      .That(max_region_area_fraction > 0 && max_region_area_fraction <= 1, "max_region_area_fraction",
            "must be in (0, 1], got " + FormatOptionNumber(max_region_area_fraction))
      .That(!window_scales.empty(), "window_scales", "must not be empty");
  for (double scale : window_scales) check.Positive("window_scales", scale);
}

FloodCannySegmentation SegmentFloodCanny(const cv::Mat& image, const FloodCannyOptions& options) {
  options.Check();
  if (image.empty() || image.depth() != CV_8U || (image.channels() != 1 && image.channels() != 3)) {
    throw std::invalid_argument("SegmentFloodCanny: image must be 8-bit grey or BGR (got type " +
                                std::to_string(image.type()) + ")");
  }
  cv::Mat gray;
  if (image.channels() == 3) {
    cv::cvtColor(image, gray, cv::COLOR_BGR2GRAY);
  } else {
    gray = image;
  }
  cv::Mat smooth;  // a new buffer: `gray` may share the caller's pixels
  if (options.blur_sigma_px > 0) {
    cv::GaussianBlur(gray, smooth, cv::Size(0, 0), options.blur_sigma_px);
  } else {
    smooth = gray;
  }
  cv::Mat edges;
  cv::Canny(smooth, edges, options.canny_low, options.canny_high);
  if (options.edge_dilation_px > 0) {
    const int side = 2 * options.edge_dilation_px + 1;
    cv::dilate(edges, edges, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(side, side)));
  }
  // Flood fill bounded only by edges == 4-connected components of the non-edge pixels.
  cv::Mat free_space = edges == 0;
  FloodCannySegmentation result;
  cv::Mat stats, centroids;
  const int count = cv::connectedComponentsWithStats(free_space, result.labels, stats, centroids, 4, CV_32S);
  const double max_area = options.max_region_area_fraction * image.total();
  for (int label = 1; label < count; ++label) {
    const int area = stats.at<int>(label, cv::CC_STAT_AREA);
    if (area < options.min_region_area_px || area > max_area) continue;
    FloodCannyRegion region;
    region.bounding_box =
        cv::Rect(stats.at<int>(label, cv::CC_STAT_LEFT), stats.at<int>(label, cv::CC_STAT_TOP),
                 stats.at<int>(label, cv::CC_STAT_WIDTH), stats.at<int>(label, cv::CC_STAT_HEIGHT));
    region.area_px = area;
    region.centroid = {centroids.at<double>(label, 0), centroids.at<double>(label, 1)};
    result.regions.push_back(region);
  }
  return result;
}

std::vector<cv::Rect> FloodCannyWindows(const FloodCannySegmentation& segmentation, cv::Size image_size,
                                        const FloodCannyOptions& options) {
  options.Check();
  std::vector<cv::Rect> windows;
  const cv::Rect image(0, 0, image_size.width, image_size.height);
  for (const FloodCannyRegion& region : segmentation.regions) {
    for (double scale : options.window_scales) {
      const double width = region.bounding_box.width * scale;
      const double height = region.bounding_box.height * scale;
      const cv::Rect window =
          cv::Rect(cvRound(region.centroid.x - width / 2), cvRound(region.centroid.y - height / 2),
                   cvRound(width), cvRound(height)) &
          image;
      if (window.area() > 0) windows.push_back(window);
    }
  }
  return windows;
}

}  // namespace robotd::perception
