#pragma once
// The real photographs Debian's opencv-doc ships (ROBOTD_OPENCV_DATA_DIR), as the recognition
// benchmarks read them: a missing photo ends the program with a message naming it.
#include <cstdio>
#include <cstdlib>
#include <string>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

namespace robotd::bench {

inline cv::Mat ReadOpenCvPhoto(const char* program, const std::string& name) {
  const cv::Mat image = cv::imread(std::string(ROBOTD_OPENCV_DATA_DIR) + "/" + name, cv::IMREAD_COLOR);
  if (image.empty()) {
    std::fprintf(stderr, "%s: cannot read %s\n", program, name.c_str());
    std::exit(1);
  }
  return image;
}

}  // namespace robotd::bench
