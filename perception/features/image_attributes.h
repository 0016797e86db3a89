#pragma once
// Cheap global image attributes that the method selector (thesis ch. 7) uses to decide whether a
// frame is worth recognizing and with which method: mean, standard deviation and histogram
// entropy of the grey levels, on the full image and on a 10x10 reduction, and the DoG count.
#include <opencv2/core.hpp>

#include "perception/features/feature_options.h"

namespace robotd::perception {

struct IntensityStatistics {
  double mean = 0;          // grey level, 0..255
  double stddev = 0;        // grey levels, population standard deviation
  double entropy_bits = 0;  // Shannon entropy of the 256-bin grey histogram, bits (0..8)
};

struct ImageAttributes {
  IntensityStatistics full;  // on the whole image
  IntensityStatistics
      reduced;         // on the image reduced to 10x10 by area averaging (thesis 7: "10 by 10 pixels")
  int dog_count = -1;  // DoG interest points (thesis 7, "DoG" state space); -1 when not computed
};

struct ImageAttributeOptions {
  int reduced_side_px = 10;  // side of the reduced image; thesis ch. 7
  bool count_dog = true;     // the DoG count costs a DoG detection; skip it when unused
  DogOptions dog;            // detector settings for the count

  void Check() const;  // throws std::invalid_argument naming the field
};

IntensityStatistics ComputeIntensityStatistics(const cv::Mat& gray8);

// Throws InvalidImageError for empty, wrongly typed or tiny images.
ImageAttributes ComputeImageAttributes(const cv::Mat& image, const ImageAttributeOptions& options = {});

}  // namespace robotd::perception
