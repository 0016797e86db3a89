#include "perception/features/feature.h"

#include <cassert>
#include <cmath>
#include <iterator>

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

namespace {

// Name and short label of each detector, indexed by DetectorKind (numbered 0 .. count - 1).
struct DetectorNames {
  const char* name;
  const char* label;
};
constexpr DetectorNames kDetectorNames[] = {{"DoG", "D"},
                                            {"MSER", "M"},
                                            {"Harris-Affine", "HA"},
                                            {"Hessian-Affine", "HE"},
                                            {"Harris-Laplace", "HL"},
                                            {"Hessian-Laplace", "HEL"}};
static_assert(std::size(kDetectorNames) == kDetectorKindCount, "one entry per DetectorKind");

const DetectorNames* NamesOf(DetectorKind kind) {
  const auto index = static_cast<size_t>(kind);
  return index < std::size(kDetectorNames) ? &kDetectorNames[index] : nullptr;
}

}  // namespace

std::string_view DetectorName(DetectorKind kind) {
  const DetectorNames* names = NamesOf(kind);
  return names != nullptr ? names->name : "unknown";
}

std::string_view DetectorLabel(DetectorKind kind) {
  const DetectorNames* names = NamesOf(kind);
  return names != nullptr ? names->label : "?";
}

}  // namespace robotd::perception
