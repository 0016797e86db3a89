#include "perception/features/internal/covariant_scale_space.h"

#include <cassert>
#include <cmath>
#include <new>

#include "perception/features/sift_normalization.h"

extern "C" {
#include <vl/imopv.h>
}

namespace robotd::perception::internal {

namespace {

VlFrameOrientedEllipse ToVlFrame(cv::Point2f position, const cv::Matx22f& frame) {
  VlFrameOrientedEllipse vl_frame;
  vl_frame.x = position.x;
  vl_frame.y = position.y;
  vl_frame.a11 = frame(0, 0);
  vl_frame.a12 = frame(0, 1);
  vl_frame.a21 = frame(1, 0);
  vl_frame.a22 = frame(1, 1);
  return vl_frame;
}

}  // namespace

CovariantScaleSpace::CovariantScaleSpace(VlCovDetMethod method, const CovariantOptions& options,
                                         const cv::Mat& gray8) {
  assert(gray8.type() == CV_8UC1);
  covdet_ = vl_covdet_new(method);
  if (covdet_ == nullptr) throw std::bad_alloc();
  vl_covdet_set_first_octave(covdet_, options.first_octave);
  vl_covdet_set_num_octaves(covdet_, options.num_octaves);
  vl_covdet_set_octave_resolution(covdet_, static_cast<vl_size>(options.octave_resolution));
  vl_covdet_set_base_scale(covdet_, options.base_scale);
  vl_covdet_set_edge_threshold(covdet_, options.edge_threshold);
  vl_covdet_set_laplacian_peak_threshold(covdet_, options.laplacian_peak_threshold);
  vl_covdet_set_max_num_orientations(covdet_, static_cast<vl_size>(options.max_orientations));
  const bool harris =
      method == VL_COVDET_METHOD_HARRIS_LAPLACE || method == VL_COVDET_METHOD_MULTISCALE_HARRIS;
  vl_covdet_set_peak_threshold(covdet_,
                               harris ? options.harris_peak_threshold : options.hessian_peak_threshold);
  // Regions near the border are sampled with edge padding instead of being dropped.
  vl_covdet_set_allow_padded_warping(covdet_, VL_TRUE);

  cv::Mat image;
  gray8.convertTo(image, CV_32F, 1.0 / 255.0);
  if (!image.isContinuous()) image = image.clone();
  sift_ = vl_sift_new(16, 16, 1, 3, 0);
  if (sift_ == nullptr) {
    vl_covdet_delete(covdet_);
    throw std::bad_alloc();
  }
  vl_sift_set_magnif(sift_, 3.0);
  if (vl_covdet_put_image(covdet_, image.ptr<float>(), static_cast<vl_size>(image.cols),
                          static_cast<vl_size>(image.rows)) != VL_ERR_OK) {
    vl_sift_delete(sift_);
    vl_covdet_delete(covdet_);
    throw std::bad_alloc();
  }
}

CovariantScaleSpace::~CovariantScaleSpace() {
  vl_sift_delete(sift_);
  vl_covdet_delete(covdet_);
}

std::vector<double> CovariantScaleSpace::Orientations(cv::Point2f position, const cv::Matx22f& frame) const {
  vl_size count = 0;
  const VlCovDetFeatureOrientation* orientations =
      vl_covdet_extract_orientations_for_frame(covdet_, &count, ToVlFrame(position, frame));
  std::vector<double> angles;
  angles.reserve(count);
  for (vl_size i = 0; i < count; ++i) angles.push_back(orientations[i].angle);
  return angles;
}

void CovariantScaleSpace::Describe(const Feature& feature, const DescriptorOptions& options,
                                   float* descriptor) const {
  const int side = 2 * options.patch_resolution + 1;
  std::vector<float> patch(static_cast<size_t>(side) * side);
  std::vector<float> gradient(2 * patch.size());
  vl_covdet_extract_patch_for_frame(covdet_, patch.data(), static_cast<vl_size>(options.patch_resolution),
                                    options.patch_extent, options.patch_smoothing,
                                    ToVlFrame(feature.position, feature.Frame()));
  vl_imgradient_polar_f(gradient.data(), gradient.data() + 1, 2, 2 * static_cast<vl_size>(side), patch.data(),
                        static_cast<vl_size>(side), static_cast<vl_size>(side), static_cast<vl_size>(side));
  // The SIFT filter object only carries the descriptor geometry: 4x4 cells of magnif * sigma
  // patch pixels, with sigma chosen so the cells fill the patch (patch_extent = 2.5 cells).
  const double patch_step = options.patch_extent / options.patch_resolution;  // frame units per patch pixel
  const double sigma_px = options.patch_extent / (3.0 * (4 + 1) / 2) / patch_step;
  const double centre = (side - 1) / 2.0;
  vl_sift_calc_raw_descriptor(sift_, gradient.data(), descriptor, side, side, centre, centre, sigma_px, 0.0);
  NormalizeSiftDescriptor(descriptor, kSiftDimensions, options.clip_threshold);
}

cv::Mat CovariantScaleSpace::DescribeAll(const std::vector<Feature>& features,
                                         const DescriptorOptions& options) const {
  cv::Mat descriptors(static_cast<int>(features.size()), kSiftDimensions, CV_32F);
  for (size_t i = 0; i < features.size(); ++i)
    Describe(features[i], options, descriptors.ptr<float>(static_cast<int>(i)));
  return descriptors;
}

}  // namespace robotd::perception::internal
