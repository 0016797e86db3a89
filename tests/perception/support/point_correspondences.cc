#include "perception/support/point_correspondences.h"

#include <random>

namespace robotd::test_support {

std::vector<perception::PointCorrespondence> NoisyCorrespondences(
    const std::function<cv::Point2d(cv::Point2d)>& map, int inliers, int outliers, double noise_px,
    uint64_t seed, const cv::Rect2d& model_area, const cv::Rect2d& outlier_frame_area) {
  std::mt19937_64 random(seed);
  std::uniform_real_distribution<double> x(model_area.x, model_area.x + model_area.width);
  std::uniform_real_distribution<double> y(model_area.y, model_area.y + model_area.height);
  std::uniform_real_distribution<double> frame_x(outlier_frame_area.x,
                                                 outlier_frame_area.x + outlier_frame_area.width);
  std::uniform_real_distribution<double> frame_y(outlier_frame_area.y,
                                                 outlier_frame_area.y + outlier_frame_area.height);
  std::normal_distribution<double> noise(0, noise_px);
  std::vector<perception::PointCorrespondence> points;
  for (int i = 0; i < inliers; ++i) {
    const cv::Point2d model(x(random), y(random));
    points.push_back({model, map(model) + cv::Point2d(noise(random), noise(random))});
  }
  for (int i = 0; i < outliers; ++i)
    points.push_back({{x(random), y(random)}, {frame_x(random), frame_y(random)}});
  return points;
}

}  // namespace robotd::test_support
