#include "perception/features/internal/covariant_detector.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <numeric>
#include <vector>

namespace robotd::perception::internal {

bool IsCovariantDetector(DetectorKind kind) {
  return kind == DetectorKind::kHarrisAffine || kind == DetectorKind::kHessianAffine ||
         kind == DetectorKind::kHarrisLaplace || kind == DetectorKind::kHessianLaplace;
}

VlCovDetMethod CovariantMethod(DetectorKind kind) {
  assert(IsCovariantDetector(kind));
  return (kind == DetectorKind::kHarrisAffine || kind == DetectorKind::kHarrisLaplace)
             ? VL_COVDET_METHOD_HARRIS_LAPLACE
             : VL_COVDET_METHOD_HESSIAN_LAPLACE;
}

FeatureSet DetectCovariant(DetectorKind kind, const CovariantScaleSpace& scale_space,
                           const CovariantOptions& options, const DescriptorOptions& descriptor_options,
                           int max_features) {
  VlCovDet* covdet = scale_space.get();
  // Detection includes the Laplacian characteristic-scale selection for the *-Laplace methods
  // (eq. 2.7): points with no LoG extremum across scales are dropped.
  vl_covdet_detect(covdet);
  vl_covdet_drop_features_outside(covdet, options.boundary_margin_px);
  if (kind == DetectorKind::kHarrisAffine || kind == DetectorKind::kHessianAffine) {
    // Iterative shape adaptation (thesis 2.4.1 steps 2-7); non-converging regions are dropped.
    vl_covdet_extract_affine_shape(covdet);
  }
  vl_covdet_extract_orientations(covdet);

  const vl_size count = vl_covdet_get_num_features(covdet);
  const auto* detected = static_cast<const VlCovDetFeature*>(vl_covdet_get_features(covdet));
  std::vector<int> order;
  order.reserve(count);
  for (vl_size i = 0; i < count; ++i) {
    const VlFrameOrientedEllipse& f = detected[i].frame;
    // Degenerate or mirrored frames cannot be described consistently; VLFeat does not produce
    // them for real images, but a sanity check is cheap.
    if (f.a11 * f.a22 - f.a12 * f.a21 > 0 && std::isfinite(f.x) && std::isfinite(f.y)) {
      order.push_back(static_cast<int>(i));
    }
  }
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
    return std::abs(detected[a].peakScore) > std::abs(detected[b].peakScore);
  });
  if (max_features > 0 && static_cast<int>(order.size()) > max_features) order.resize(max_features);

  FeatureSet set;
  set.features.reserve(order.size());
  for (int index : order) {
    const VlFrameOrientedEllipse& f = detected[index].frame;
    set.features.push_back(FeatureFromFrame({f.x, f.y}, cv::Matx22f(f.a11, f.a12, f.a21, f.a22), kind,
                                            detected[index].peakScore));
  }
  set.descriptors = scale_space.DescribeAll(set.features, descriptor_options);
  return set;
}

}  // namespace robotd::perception::internal
