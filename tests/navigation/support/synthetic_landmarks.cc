#include "navigation/support/synthetic_landmarks.h"

#include <cmath>
#include <random>

namespace robotd::test_support {

std::vector<Landmark> LandmarksOnWalls(double width_m, double depth_m, int count, uint64_t seed) {
  std::mt19937_64 random(seed);
  std::uniform_real_distribution<double> along(0, 2 * (width_m + depth_m));
  std::uniform_real_distribution<double> height(0, 2.5);
  std::vector<Landmark> landmarks;
  for (int i = 0; i < count; ++i) {
    double s = along(random);
    cv::Point2d p;
    if (s < width_m) {
      p = {s, 0};
    } else if ((s -= width_m) < depth_m) {
      p = {width_m, s};
    } else if ((s -= depth_m) < width_m) {
      p = {width_m - s, depth_m};
    } else {
      p = {0, depth_m - (s - width_m)};
    }
    landmarks.push_back({p, height(random)});
  }
  return landmarks;
}

navigation::PlaceSignature SignatureSeenFrom(const std::vector<Landmark>& landmarks,
                                             const drivers::Pose2D& pose) {
  navigation::PlaceSignature signature;
  for (const Landmark& landmark : landmarks) {
    const double dx = landmark.position_m.x - pose.x_m, dy = landmark.position_m.y - pose.y_m;
    navigation::PlaceFeature feature;
    feature.bearing_rad = navigation::WrapAngle(std::atan2(dy, dx) - pose.theta_rad);
    feature.elevation_rad = std::atan2(landmark.height_m - kCameraHeightM, std::hypot(dx, dy));
    signature.features.push_back(feature);
  }
  signature.descriptors = cv::Mat(static_cast<int>(signature.features.size()), perception::kSiftDimensions,
                                  CV_32F, cv::Scalar(0));
  return signature;
}

}  // namespace robotd::test_support
