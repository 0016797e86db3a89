#pragma once
// Harris-/Hessian-Laplace and -Affine regions with VLFeat covdet (Mikolajczyk & Schmid 2004,
// thesis 2.4.1), described with SIFT on the normalized patch.
#include "perception/features/feature.h"
#include "perception/features/feature_options.h"
#include "perception/features/internal/covariant_scale_space.h"

namespace robotd::perception::internal {

// True for the four detectors this file handles.
bool IsCovariantDetector(DetectorKind kind);

// The VLFeat method behind a covariant detector kind: Harris-Laplace for Harris-*, Hessian-Laplace
// for Hessian-*.
VlCovDetMethod CovariantMethod(DetectorKind kind);

// Runs detection (with affine adaptation for the -Affine kinds) on `scale_space`, which must have
// been built with CovariantMethod(kind). Orientation duplicates count towards max_features.
FeatureSet DetectCovariant(DetectorKind kind, const CovariantScaleSpace& scale_space,
                           const CovariantOptions& options, const DescriptorOptions& descriptor_options,
                           int max_features);

}  // namespace robotd::perception::internal
