#pragma once
// The panorama for people (thesis ch. 3.1, step 3): the projected shots placed on the cylinder,
// their gains equalized on the overlaps (automatic camera gain makes intensity jumps, Fig. 3.1),
// and every two consecutive shots blended linearly across their overlap. Localization never uses
// this image: place features come from the projected shots (place_features.h).
#include <opencv2/core.hpp>
#include <string>

#include "navigation/panorama.h"

namespace robotd::navigation {

struct PanoramaStitchingOptions {
  // Scale each shot's brightness so that overlaps agree before blending (chosen: on).
  bool gain_compensation = true;
  // Output height in rows; 0 keeps the shots' resolution (2 pi f columns for a closed circle,
  // about 4,850 x 480 with the thesis camera; the thesis' were 5058 x 500).
  int height_px = 0;
  void Check() const;
};

struct StitchedPanorama {
  cv::Mat image;                // BGR (or grey, as the shots); bearing pi at column 0 for a closed circle
  std::vector<double> gains;    // one per shot, applied before blending (1 without compensation)
  double left_bearing_rad = 0;  // bearing of column 0; columns advance by -1/f rad
  double focal_length_px = 0;   // of the output (scaled with height_px)
  double cpu_ms = 0;            // thread CPU time of the stitching
};

StitchedPanorama StitchPanorama(const Panorama& panorama, const PanoramaStitchingOptions& options = {});

// A small image of the panorama for the map (JPEG bytes), `width_px` wide.
std::string PanoramaThumbnail(const cv::Mat& image, int width_px = 480, int jpeg_quality = 80);

}  // namespace robotd::navigation
