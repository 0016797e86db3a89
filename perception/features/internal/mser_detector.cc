#include "perception/features/internal/mser_detector.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <opencv2/features2d.hpp>

namespace robotd::perception::internal {

RegionMoments ComputeRegionMoments(const std::vector<cv::Point>& pixels) {
  RegionMoments moments{{0, 0}, cv::Matx22d::zeros()};
  if (pixels.empty()) return moments;
  double sx = 0, sy = 0;
  for (const cv::Point& p : pixels) {
    sx += p.x;
    sy += p.y;
  }
  const double n = static_cast<double>(pixels.size());
  moments.mean = {sx / n, sy / n};
  double cxx = 0, cxy = 0, cyy = 0;
  for (const cv::Point& p : pixels) {
    const double dx = p.x - moments.mean.x, dy = p.y - moments.mean.y;
    cxx += dx * dx;
    cxy += dx * dy;
    cyy += dy * dy;
  }
  constexpr double kPixelVariance = 1.0 / 12.0;  // variance of a uniform unit interval
  moments.covariance = {cxx / n + kPixelVariance, cxy / n, cxy / n, cyy / n + kPixelVariance};
  return moments;
}

cv::Matx22f MserFrame(const RegionMoments& moments, double measurement_region_scale) {
  // Symmetric square root through the eigen-decomposition C = V diag(l) V^T.
  cv::Matx21d eigenvalues;
  cv::Matx22d eigenvectors;  // rows are eigenvectors
  cv::eigen(moments.covariance, eigenvalues, eigenvectors);
  const cv::Matx22d root_diagonal(std::sqrt(std::max(eigenvalues(0), 0.0)), 0, 0,
                                  std::sqrt(std::max(eigenvalues(1), 0.0)));
  const cv::Matx22d root = eigenvectors.t() * root_diagonal * eigenvectors;
  const double factor = measurement_region_scale / 3.0;
  return cv::Matx22f(static_cast<float>(factor * root(0, 0)), static_cast<float>(factor * root(0, 1)),
                     static_cast<float>(factor * root(1, 0)), static_cast<float>(factor * root(1, 1)));
}

FeatureSet DetectMser(const cv::Mat& gray8, const CovariantScaleSpace& scale_space,
                      const MserOptions& options, const DescriptorOptions& descriptor_options,
                      int max_features) {
  const int max_area = std::max(options.min_area_px + 1,
                                static_cast<int>(options.max_area_fraction * gray8.rows * gray8.cols));
  cv::Ptr<cv::MSER> mser = cv::MSER::create(options.delta, options.min_area_px, max_area,
                                            options.max_variation, options.min_diversity);
  std::vector<std::vector<cv::Point>> regions;
  std::vector<cv::Rect> boxes;
  mser->detectRegions(gray8, regions, boxes);

  // The strongest regions first; for MSER we rank by area (larger regions are more distinctive
  // and more stable under blur), since OpenCV does not report the stability score.
  std::vector<int> order(regions.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](int a, int b) { return regions[a].size() > regions[b].size(); });

  FeatureSet set;
  for (int index : order) {
    const RegionMoments moments = ComputeRegionMoments(regions[index]);
    const cv::Matx22f frame = MserFrame(moments, options.measurement_region_scale);
    if (cv::determinant(frame) <= 0) continue;
    const cv::Point2f position(static_cast<float>(moments.mean.x), static_cast<float>(moments.mean.y));
    const float response = static_cast<float>(regions[index].size());
    for (double angle : scale_space.Orientations(position, frame)) {
      const float c = static_cast<float>(std::cos(angle)), s = static_cast<float>(std::sin(angle));
      const cv::Matx22f oriented = frame * cv::Matx22f(c, -s, s, c);
      set.features.push_back(FeatureFromFrame(position, oriented, DetectorKind::kMser, response));
      if (max_features > 0 && static_cast<int>(set.features.size()) >= max_features) break;
    }
    if (max_features > 0 && static_cast<int>(set.features.size()) >= max_features) break;
  }
  set.descriptors = scale_space.DescribeAll(set.features, descriptor_options);
  return set;
}

}  // namespace robotd::perception::internal
