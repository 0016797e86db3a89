#pragma once
// The floodcanny segmentation of the thesis (ch. 6): Canny edges are hard boundaries of a flood
// fill, and every region of at least 900 pixels proposes five windows of different sizes centred
// on it. With no intensity tolerance, flooding every unvisited pixel within the edges gives
// exactly the connected components of the non-edge pixels, which is how it is computed.
#include <opencv2/core.hpp>
#include <vector>

namespace robotd::perception {

struct FloodCannyOptions {
  double blur_sigma_px = 1.0;             // Gaussian smoothing before Canny (0 = none); removes pixel noise
  double canny_low = 40;                  // hysteresis thresholds on the Sobel gradient, 8-bit scale
  double canny_high = 120;                // (Canny's suggested 1:3 ratio)
  int edge_dilation_px = 1;               // grows edges so one-pixel gaps do not join regions
  int min_region_area_px = 900;           // thesis ch. 6: regions "bigger than 900 pixels"
  double max_region_area_fraction = 1.0;  // regions larger than this share of the image are skipped
  // Sides of the five windows relative to the region's bounding box (thesis: "five sub-windows
  // of different size centered in the segmented area").
  std::vector<double> window_scales{0.5, 0.75, 1.0, 1.25, 1.5};

  void Check() const;  // throws std::invalid_argument naming the field
};

struct FloodCannyRegion {
  cv::Rect bounding_box;
  int area_px = 0;
  cv::Point2d centroid;
};

struct FloodCannySegmentation {
  cv::Mat labels;                         // CV_32S, 0 on edges, region ids from 1
  std::vector<FloodCannyRegion> regions;  // only those within the area limits
};

// `image` is 8-bit grey or BGR. Throws std::invalid_argument for an empty or other image.
FloodCannySegmentation SegmentFloodCanny(const cv::Mat& image, const FloodCannyOptions& options);

// Windows centred on each region's centroid, clipped to the image; empty windows are dropped.
std::vector<cv::Rect> FloodCannyWindows(const FloodCannySegmentation& segmentation, cv::Size image_size,
                                        const FloodCannyOptions& options);

}  // namespace robotd::perception
