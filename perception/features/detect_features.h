#pragma once
// Entry point of local-feature extraction: any combination of detectors in one call, e.g.
// DetectFeatures(image, "M+HA+HE") as in thesis Table 3.1. Pure: image in, features out.
#include <opencv2/core.hpp>
#include <string_view>
#include <vector>

#include "perception/features/feature.h"
#include "perception/features/feature_options.h"

namespace robotd::perception {

// Parses a detector combination written with the thesis' labels joined by '+':
//   D (DoG), M (MSER), HA (Harris-Affine), HE (Hessian-Affine), HL (Harris-Laplace),
//   HEL (Hessian-Laplace). Long names (DoG, MSER, Harris-Affine, HarrisAffine, ...) are accepted
//   too, case-insensitively. A trailing descriptor label "S" (SIFT, the only descriptor) is
//   accepted and ignored; "G" (GLOH) is rejected as not implemented. Duplicates are removed,
//   order is kept. Throws std::invalid_argument naming the unknown label.
std::vector<DetectorKind> ParseDetectorCombination(std::string_view combination);

// Inverse of ParseDetectorCombination: {kMser, kHarrisAffine} -> "M+HA".
std::string FormatDetectorCombination(const std::vector<DetectorKind>& detectors);

// For an options struct's Check(): what is wrong with `combination` (ParseDetectorCombination's
// message), or "" when it names detectors.
std::string DetectorCombinationProblem(std::string_view combination);

// Detects features with every listed detector and describes them with SIFT on each region's
// normalized patch (DoG uses OpenCV's own SIFT descriptor, as the thesis used Lowe's). The image
// may be grey or BGR 8-bit; throws InvalidImageError for empty, wrongly typed or tiny images.
FeatureSet DetectFeatures(const cv::Mat& image, const std::vector<DetectorKind>& detectors,
                          const FeatureOptions& options = {});
FeatureSet DetectFeatures(const cv::Mat& image, std::string_view combination,
                          const FeatureOptions& options = {});

}  // namespace robotd::perception
