#include "navigation/support/localization_synthetic_places.h"

#include <cmath>
#include <random>

namespace robotd::navigation::synthetic_places {

namespace localization_synthetic_places {

cv::Mat RandomDescriptor(std::mt19937_64& random) {
  // Positive, sparse-ish values like a SIFT histogram, unit length.
  std::exponential_distribution<float> value(1.0f);
  cv::Mat row(1, perception::kSiftDimensions, CV_32F);
  for (int i = 0; i < row.cols; ++i) row.at<float>(0, i) = value(random);
  return row / cv::norm(row);
}

}  // namespace localization_synthetic_places

SyntheticRoom MakeRoom(int count, double half_size_m, uint64_t seed) {
  std::mt19937_64 random(seed);
  std::uniform_real_distribution<double> along(-half_size_m, half_size_m), height(-0.8, 1.2);
  std::uniform_int_distribution<int> wall(0, 3), kind(0, 2);
  const perception::DetectorKind kinds[3] = {perception::DetectorKind::kMser,
                                             perception::DetectorKind::kHarrisAffine,
                                             perception::DetectorKind::kHessianAffine};
  SyntheticRoom room;
  room.seed = seed;
  room.descriptors = cv::Mat(0, perception::kSiftDimensions, CV_32F);
  for (int i = 0; i < count; ++i) {
    const double a = along(random);
    cv::Vec3d p;
    switch (wall(random)) {
      case 0:
        p = {a, 0, half_size_m};
        break;
      case 1:
        p = {a, 0, -half_size_m};
        break;
      case 2:
        p = {half_size_m, 0, a};
        break;
      default:
        p = {-half_size_m, 0, a};
        break;
    }
    p[1] = height(random);
    room.landmarks.push_back(p);
    room.descriptors.push_back(localization_synthetic_places::RandomDescriptor(random));
    room.detectors.push_back(kinds[kind(random)]);
  }
  return room;
}

PlaceSignature ViewRoom(const SyntheticRoom& room, const FloorPose& pose, const ViewOptions& options) {
  std::mt19937_64 random(options.seed * 1000003 + room.seed);
  std::normal_distribution<float> descriptor_noise(0, static_cast<float>(options.descriptor_noise));
  std::normal_distribution<double> angle_noise(0, options.bearing_noise_rad);
  std::uniform_real_distribution<double> unit(0, 1), bearing(-M_PI, M_PI), elevation(-0.4, 0.4);
  PlaceSignature signature;
  signature.detectors = "M+HA+HE";
  signature.focal_length_px = 772.5;
  auto add = [&](double b, double e, perception::DetectorKind kind, const cv::Mat& descriptor) {
    cv::Mat noisy = descriptor.clone();
    for (int i = 0; i < noisy.cols; ++i)
      noisy.at<float>(0, i) = std::max(0.0f, noisy.at<float>(0, i) + descriptor_noise(random));
    noisy /= cv::norm(noisy);
    signature.features.push_back({WrapAngle(b + angle_noise(random)), e + angle_noise(random), 3.0f, kind});
    signature.descriptors.push_back(noisy);
  };
  for (size_t i = 0; i < room.landmarks.size(); ++i) {
    if (unit(random) < options.drop_fraction) continue;
    const cv::Vec3d& p = room.landmarks[i];
    const double dx = p[0] - pose.x_m, dz = p[2] - pose.z_m;
    const double range = std::hypot(dx, dz);
    if (range < 0.3) continue;
    add(std::atan2(dx, dz) - pose.heading_rad, std::atan2(p[1], range), room.detectors[i],
        room.descriptors.row(static_cast<int>(i)));
  }
  std::uniform_int_distribution<int> kind(1, 3);
  for (int i = 0; i < options.clutter; ++i) {
    add(bearing(random), elevation(random), static_cast<perception::DetectorKind>(kind(random)),
        localization_synthetic_places::RandomDescriptor(random));
  }
  return signature;
}

double TrueYaw(const FloorPose& query, const FloorPose& reference) {
  return WrapAngle(query.heading_rad - reference.heading_rad);
}

double TrueTranslationDirection(const FloorPose& query, const FloorPose& reference) {
  return WrapAngle(std::atan2(query.x_m - reference.x_m, query.z_m - reference.z_m) - reference.heading_rad);
}

}  // namespace robotd::navigation::synthetic_places
