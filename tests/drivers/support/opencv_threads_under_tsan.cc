// Under ThreadSanitizer, OpenCV runs its parallel loops on the calling thread: OpenCV's
// parallel_for_ hands work to TBB, whose task hand-off is not instrumented, so memory a TBB
// worker allocates and the caller frees (cv::SIFT's keypoints, cv::Mat buffers) is reported as
// a race that is not one. Our own threads are all still checked. (OPENCV_FOR_THREADS_NUM does
// not reach Debian's TBB backend; cv::setNumThreads(1) does.)
#if defined(__SANITIZE_THREAD__)
#include <opencv2/core/utility.hpp>

namespace {
const bool kOpenCvSerial = [] {
  cv::setNumThreads(1);
  return true;
}();
}  // namespace
#endif
