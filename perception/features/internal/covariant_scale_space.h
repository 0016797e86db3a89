#pragma once
// Owns a VLFeat covariant detector (vl/covdet.h) holding one image's Gaussian scale space. The
// Harris/Hessian detectors run on it, and every detector's regions are warped from it into
// normalized patches for the SIFT descriptor. Internal to perception/features.
#include <opencv2/core.hpp>
#include <vector>

#include "perception/features/feature.h"
#include "perception/features/feature_options.h"

extern "C" {
#include <vl/covdet.h>
#include <vl/sift.h>
}

namespace robotd::perception::internal {

class CovariantScaleSpace {
 public:
  // `gray8` is CV_8UC1; its values are scaled to 0..1, the range VLFeat's thresholds assume.
  CovariantScaleSpace(VlCovDetMethod method, const CovariantOptions& options, const cv::Mat& gray8);
  ~CovariantScaleSpace();
  CovariantScaleSpace(const CovariantScaleSpace&) = delete;
  CovariantScaleSpace& operator=(const CovariantScaleSpace&) = delete;

  VlCovDet* get() const { return covdet_; }

  // Dominant orientations (radians) of a region given by its unoriented frame: the frame is
  // normalized to a disc and a gradient histogram is taken there (Lowe 2004 sec. 5).
  std::vector<double> Orientations(cv::Point2f position, const cv::Matx22f& frame) const;

  // SIFT descriptor (kSiftDimensions floats, normalized and clipped) of the region's patch.
  void Describe(const Feature& feature, const DescriptorOptions& options, float* descriptor) const;
  // The descriptors of all `features`, one CV_32F row each (MSER and the covariant detectors).
  cv::Mat DescribeAll(const std::vector<Feature>& features, const DescriptorOptions& options) const;

 private:
  VlCovDet* covdet_ = nullptr;
  VlSiftFilt* sift_ = nullptr;  // carries only the descriptor geometry (4x4 cells, magnification 3)
};

}  // namespace robotd::perception::internal
