#include "perception/features/feature.h"

#include <cassert>
#include <cmath>

namespace robotd::perception {

namespace {

cv::Matx22f Rotation(float angle_rad) {
  const float c = std::cos(angle_rad), s = std::sin(angle_rad);
  return {c, -s, s, c};
}

}  // namespace

cv::Matx22f Feature::Frame() const { return scale * shape * Rotation(orientation_rad); }

cv::Matx22f Feature::Ellipse() const {
  const cv::Matx22f frame = Frame();
  return frame * frame.t();
}

Feature FeatureFromFrame(cv::Point2f position, const cv::Matx22f& frame, DetectorKind detector,
                         float response) {
  const cv::Matx22d a(frame(0, 0), frame(0, 1), frame(1, 0), frame(1, 1));
  const double det = cv::determinant(a);
  assert(det > 0 && "a region frame must preserve orientation");
  // Polar decomposition A = P R from the SVD A = U S V^T: P = U S U^T, R = U V^T.
  cv::Matx22d u, vt;
  cv::Matx21d s;
  cv::SVD::compute(a, s, u, vt);
  cv::Matx22d rotation = u * vt;
  cv::Matx22d stretch = u * cv::Matx22d(s(0), 0, 0, s(1)) * u.t();
  if (cv::determinant(rotation) < 0) {
    // Cannot happen for det(A) > 0 except through rounding; keep R a proper rotation.
    rotation = a * stretch.inv();
  }
  const double scale = std::sqrt(det);
  stretch *= 1.0 / scale;
  // Symmetrize against rounding so the shape is exactly symmetric.
  const double off_diagonal = 0.5 * (stretch(0, 1) + stretch(1, 0));
  Feature feature;
  feature.position = position;
  feature.scale = static_cast<float>(scale);
  feature.orientation_rad = static_cast<float>(std::atan2(rotation(1, 0), rotation(0, 0)));
  feature.shape = cv::Matx22f(static_cast<float>(stretch(0, 0)), static_cast<float>(off_diagonal),
                              static_cast<float>(off_diagonal), static_cast<float>(stretch(1, 1)));
  feature.detector = detector;
  feature.response = response;
  return feature;
}

void FeatureSet::Append(FeatureSet&& other) {
  if (other.empty()) return;
  assert(other.descriptors.rows == static_cast<int>(other.features.size()));
  features.insert(features.end(), other.features.begin(), other.features.end());
  if (descriptors.empty()) {
    descriptors = other.descriptors;
  } else {
    cv::Mat joined;
    cv::vconcat(descriptors, other.descriptors, joined);
    descriptors = joined;
  }
  other.features.clear();
  other.descriptors = cv::Mat(0, kSiftDimensions, CV_32F);
}

FeatureSet FeatureSet::OfDetector(DetectorKind kind) const {
  FeatureSet subset;
  std::vector<int> rows;
  for (size_t i = 0; i < features.size(); ++i) {
    if (features[i].detector == kind) rows.push_back(static_cast<int>(i));
  }
  subset.features.reserve(rows.size());
  subset.descriptors = cv::Mat(static_cast<int>(rows.size()), descriptors.cols, descriptors.type());
  for (size_t j = 0; j < rows.size(); ++j) {
    subset.features.push_back(features[rows[j]]);
    descriptors.row(rows[j]).copyTo(subset.descriptors.row(static_cast<int>(j)));
  }
  return subset;
}

std::string_view DetectorName(DetectorKind kind) {
  switch (kind) {
    case DetectorKind::kDoG:
      return "DoG";
    case DetectorKind::kMser:
      return "MSER";
    case DetectorKind::kHarrisAffine:
      return "Harris-Affine";
    case DetectorKind::kHessianAffine:
      return "Hessian-Affine";
    case DetectorKind::kHarrisLaplace:
      return "Harris-Laplace";
    case DetectorKind::kHessianLaplace:
      return "Hessian-Laplace";
  }
  return "unknown";
}

std::string_view DetectorLabel(DetectorKind kind) {
  switch (kind) {
    case DetectorKind::kDoG:
      return "D";
    case DetectorKind::kMser:
      return "M";
    case DetectorKind::kHarrisAffine:
      return "HA";
    case DetectorKind::kHessianAffine:
      return "HE";
    case DetectorKind::kHarrisLaplace:
      return "HL";
    case DetectorKind::kHessianLaplace:
      return "HEL";
  }
  return "?";
}

}  // namespace robotd::perception
