#pragma once
// The one local-feature type every detector produces (thesis ch. 2.4) and the descriptor matrix
// that travels beside it. Features and descriptors are kept apart so that matching and
// vocabulary-tree quantization run over one contiguous block of memory.
#include <cstdint>
#include <opencv2/core.hpp>
#include <string_view>
#include <vector>

namespace robotd::perception {

// Length of a SIFT descriptor: 4x4 spatial cells x 8 orientation bins (Lowe 2004, thesis 2.4.2).
inline constexpr int kSiftDimensions = 128;

enum class DetectorKind : uint8_t {
  kDoG = 0,             // Difference of Gaussians (Lowe 2004), similarity covariant
  kMser = 1,            // Maximally Stable Extremal Regions (Matas 2002), affine covariant
  kHarrisAffine = 2,    // Harris-Laplace + affine shape adaptation (Mikolajczyk & Schmid 2004)
  kHessianAffine = 3,   // Hessian-Laplace + affine shape adaptation (Mikolajczyk et al 2005)
  kHarrisLaplace = 4,   // Harris corners at their characteristic (LoG) scale
  kHessianLaplace = 5,  // Hessian blobs at their characteristic (LoG) scale
};
inline constexpr int kDetectorKindCount = 6;

// A detected region in image pixels (x right, y down, pixel centres at integer coordinates).
// The region's frame maps the normalized unit disc onto the image:
//   image_point = position + Frame() * u,  with Frame() = scale * shape * R(orientation_rad).
// For a DoG blob the unit disc is one detection sigma; the descriptor window spans +-6 units
// (4 cells of 3 sigma, Lowe 2004). MSER frames are sized the same way from the measurement region.
struct Feature {
  cv::Point2f position;                    // region centre, pixels
  float scale = 1;                         // pixels; sqrt(det(Frame())), the detection sigma for DoG
  float orientation_rad = 0;               // dominant gradient direction in image coordinates (y down)
  cv::Matx22f shape = cv::Matx22f::eye();  // symmetric positive definite, det 1; identity = circle
  DetectorKind detector = DetectorKind::kDoG;
  float response = 0;  // detector strength, comparable only within one detector kind

  // The 2x2 affine frame scale * shape * R(orientation_rad) described above.
  cv::Matx22f Frame() const;
  // The ellipse matrix Frame() * Frame()^T (symmetric positive definite, pixels^2): the region is
  // { x : (x - position)^T Ellipse()^-1 (x - position) <= 1 }.
  cv::Matx22f Ellipse() const;
};

// Builds a Feature from any frame A with det(A) > 0 by polar decomposition A = P R:
// scale = sqrt(det A), shape = P / scale, orientation = angle of R.
Feature FeatureFromFrame(cv::Point2f position, const cv::Matx22f& frame, DetectorKind detector,
                         float response);

// Features of one image with their descriptors: descriptors.rows == features.size(), one row per
// feature, CV_32F, kSiftDimensions columns, continuous; every row has unit L2 norm and was
// clipped at 0.2 before the final normalization (thesis 2.4.2).
struct FeatureSet {
  std::vector<Feature> features;
  cv::Mat descriptors = cv::Mat(0, kSiftDimensions, CV_32F);

  size_t size() const { return features.size(); }
  bool empty() const { return features.empty(); }
  // Moves every feature and descriptor row of `other` to the end of this set.
  void Append(FeatureSet&& other);
  // The subset of features whose detector is `kind`, with their descriptor rows.
  FeatureSet OfDetector(DetectorKind kind) const;
};

// Long name ("Hessian-Affine") and the thesis' short label ("HE", Table 3.1).
std::string_view DetectorName(DetectorKind kind);
std::string_view DetectorLabel(DetectorKind kind);

}  // namespace robotd::perception
