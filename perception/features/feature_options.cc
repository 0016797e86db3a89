#include "perception/features/feature_options.h"

#include <sstream>
#include <stdexcept>
#include <string>

namespace robotd::perception {

namespace {

template <typename T>
void Require(bool condition, const char* field, const char* rule, T value) {
  if (condition) return;
  std::ostringstream message;
  message << field << ": must be " << rule << ", got " << value;
  throw std::invalid_argument(message.str());
}

}  // namespace

void DogOptions::Check() const {
  Require(octave_layers >= 1, "DogOptions.octave_layers", ">= 1", octave_layers);
  Require(contrast_threshold >= 0, "DogOptions.contrast_threshold", ">= 0", contrast_threshold);
  Require(edge_threshold > 0, "DogOptions.edge_threshold", "> 0", edge_threshold);
  Require(sigma > 0, "DogOptions.sigma", "> 0", sigma);
  Require(first_octave_scale >= 1 && first_octave_scale <= 2, "DogOptions.first_octave_scale", "in [1, 2]",
          first_octave_scale);
}

void FeatureOptions::Check() const {
  dog.Check();
  Require(mser.delta >= 1, "FeatureOptions.mser.delta", ">= 1", mser.delta);
  Require(mser.min_area_px >= 1, "FeatureOptions.mser.min_area_px", ">= 1", mser.min_area_px);
  Require(mser.max_area_fraction > 0 && mser.max_area_fraction <= 1, "FeatureOptions.mser.max_area_fraction",
          "in (0, 1]", mser.max_area_fraction);
  Require(mser.measurement_region_scale > 0, "FeatureOptions.mser.measurement_region_scale", "> 0",
          mser.measurement_region_scale);
  Require(covariant.first_octave >= -3, "FeatureOptions.covariant.first_octave", ">= -3",
          covariant.first_octave);
  Require(covariant.octave_resolution >= 1, "FeatureOptions.covariant.octave_resolution", ">= 1",
          covariant.octave_resolution);
  Require(covariant.base_scale > 0, "FeatureOptions.covariant.base_scale", "> 0", covariant.base_scale);
  Require(covariant.max_orientations >= 1, "FeatureOptions.covariant.max_orientations", ">= 1",
          covariant.max_orientations);
  Require(descriptor.patch_resolution >= 4, "FeatureOptions.descriptor.patch_resolution", ">= 4",
          descriptor.patch_resolution);
  Require(descriptor.patch_extent > 0, "FeatureOptions.descriptor.patch_extent", "> 0",
          descriptor.patch_extent);
  Require(descriptor.clip_threshold > 0 && descriptor.clip_threshold <= 1,
          "FeatureOptions.descriptor.clip_threshold", "in (0, 1]", descriptor.clip_threshold);
  Require(max_features_per_detector >= 0, "FeatureOptions.max_features_per_detector", ">= 0",
          max_features_per_detector);
}

}  // namespace robotd::perception
