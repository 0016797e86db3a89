#pragma once
// A small valid SIFT object database for tests that need a model file that loads (start-up,
// corrupt-file handling): one object, "poster", from a blurred random image. Needs
// robotd_perception (the daemon and integration areas link it).
#include <opencv2/core.hpp>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>

#include "perception/sift_recognition/object_database.h"

namespace robotd::test_support {

inline perception::SiftObjectDatabase OnePosterDatabase() {
  // One thread, as in the daemon: OpenCV's TBB pool would run the detectors on threads that
  // ThreadSanitizer cannot see synchronize (a false race report in the tsan build).
  cv::setNumThreads(1);
  cv::Mat image(120, 160, CV_8U);
  cv::randu(image, 0, 255);
  cv::GaussianBlur(image, image, cv::Size(0, 0), 2);
  perception::SiftObjectDatabase objects("D");
  objects.AddObject("poster", {perception::ModelImage{image, {}, {}}});
  return objects;
}

}  // namespace robotd::test_support
