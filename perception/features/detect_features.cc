#include "perception/features/detect_features.h"

#include <algorithm>
#include <cctype>
#include <memory>
#include <stdexcept>
#include <string>

#include "perception/features/image_input.h"
#include "perception/features/internal/covariant_detector.h"
#include "perception/features/internal/covariant_scale_space.h"
#include "perception/features/internal/dog_detector.h"
#include "perception/features/internal/mser_detector.h"

namespace robotd::perception {

namespace {

std::string Normalized(std::string_view label) {
  std::string text;
  for (char c : label) {
    if (c == '-' || c == '_' || c == ' ') continue;
    text.push_back(static_cast<char>(std::toupper(static_cast<unsigned char>(c))));
  }
  return text;
}

}  // namespace

std::string DetectorCombinationProblem(std::string_view combination) {
  try {
    ParseDetectorCombination(combination);
    return "";
  } catch (const std::invalid_argument& error) {
    return error.what();
  }
}

std::vector<DetectorKind> ParseDetectorCombination(std::string_view combination) {
  std::vector<DetectorKind> detectors;
  size_t start = 0;
  bool saw_descriptor = false;
  while (start <= combination.size()) {
    const size_t end = std::min(combination.find('+', start), combination.size());
    const std::string_view raw = combination.substr(start, end - start);
    const std::string label = Normalized(raw);
    start = end + 1;
    if (label.empty()) {
      throw std::invalid_argument("detector combination '" + std::string(combination) + "': empty label");
    }
    if (saw_descriptor) {
      throw std::invalid_argument("detector combination '" + std::string(combination) +
                                  "': the descriptor label must come last");
    }
    DetectorKind kind;
    if (label == "D" || label == "DOG") {
      kind = DetectorKind::kDoG;
    } else if (label == "M" || label == "MSER") {
      kind = DetectorKind::kMser;
    } else if (label == "HA" || label == "HARRISAFFINE" || label == "HARAFF") {
      kind = DetectorKind::kHarrisAffine;
    } else if (label == "HE" || label == "HESSIANAFFINE" || label == "HESAFF") {
      kind = DetectorKind::kHessianAffine;
    } else if (label == "HL" || label == "HARRISLAPLACE" || label == "HARLAP") {
      kind = DetectorKind::kHarrisLaplace;
    } else if (label == "HEL" || label == "HESSIANLAPLACE" || label == "HESLAP") {
      kind = DetectorKind::kHessianLaplace;
    } else if (label == "S" || label == "SIFT") {
      saw_descriptor = true;
      continue;
    } else if (label == "G" || label == "GLOH") {
      throw std::invalid_argument("detector combination '" + std::string(combination) +
                                  "': the GLOH descriptor is not implemented (see docs/features.md); use S");
    } else {
      throw std::invalid_argument("detector combination '" + std::string(combination) + "': unknown label '" +
                                  std::string(raw) + "' (known: D, M, HA, HE, HL, HEL, and S)");
    }
    if (std::find(detectors.begin(), detectors.end(), kind) == detectors.end()) detectors.push_back(kind);
  }
  if (detectors.empty()) {
    throw std::invalid_argument("detector combination '" + std::string(combination) + "' names no detector");
  }
  return detectors;
}

std::string FormatDetectorCombination(const std::vector<DetectorKind>& detectors) {
  std::string text;
  for (DetectorKind kind : detectors) {
    if (!text.empty()) text += '+';
    text += DetectorLabel(kind);
  }
  return text;
}

FeatureSet DetectFeatures(const cv::Mat& image, const std::vector<DetectorKind>& detectors,
                          const FeatureOptions& options) {
  const cv::Mat gray = ToGray8(image, "DetectFeatures");
  options.Check();
  FeatureSet all;
  // MSER regions are described on a Gaussian scale space. VLFeat's level layout depends on the
  // method, so MSER always uses a Hessian-Laplace one (reused when a Hessian detector built it),
  // which keeps MSER features identical whatever the combination.
  std::unique_ptr<internal::CovariantScaleSpace> description_space;
  for (DetectorKind kind : detectors) {
    if (kind == DetectorKind::kDoG) {
      all.Append(internal::DetectDog(gray, options.dog, options.max_features_per_detector,
                                     options.descriptor.clip_threshold));
    } else if (internal::IsCovariantDetector(kind)) {
      auto space = std::make_unique<internal::CovariantScaleSpace>(internal::CovariantMethod(kind),
                                                                   options.covariant, gray);
      all.Append(internal::DetectCovariant(kind, *space, options.covariant, options.descriptor,
                                           options.max_features_per_detector));
      if (!description_space && internal::CovariantMethod(kind) == VL_COVDET_METHOD_HESSIAN_LAPLACE) {
        description_space = std::move(space);
      }
    }
  }
  if (std::find(detectors.begin(), detectors.end(), DetectorKind::kMser) != detectors.end()) {
    if (!description_space) {
      description_space = std::make_unique<internal::CovariantScaleSpace>(VL_COVDET_METHOD_HESSIAN_LAPLACE,
                                                                          options.covariant, gray);
    }
    all.Append(internal::DetectMser(gray, *description_space, options.mser, options.descriptor,
                                    options.max_features_per_detector));
  }
  return all;
}

FeatureSet DetectFeatures(const cv::Mat& image, std::string_view combination, const FeatureOptions& options) {
  return DetectFeatures(image, ParseDetectorCombination(combination), options);
}

}  // namespace robotd::perception
