#include "perception/features/feature_options.h"

#include <string>

#include "core/options_check.h"

namespace robotd::perception {

void DogOptions::Check() const {
  const OptionsCheck check("DogOptions");
  check.AtLeast("octave_layers", octave_layers, 1)
      .AtLeast("contrast_threshold", contrast_threshold, 0)
      .Positive("edge_threshold", edge_threshold)
      .Positive("sigma", sigma)
      .InRange("first_octave_scale", first_octave_scale, 1, 2);
}

void MserOptions::Check() const {
  const OptionsCheck check("MserOptions");
  check.AtLeast("delta", delta, 1)
      .AtLeast("min_area_px", min_area_px, 1)
      .That(max_area_fraction > 0 && max_area_fraction <= 1, "max_area_fraction",
            "must be in (0, 1], got " + FormatOptionNumber(max_area_fraction))
      .AtLeast("max_variation", max_variation, 0)
      .AtLeast("min_diversity", min_diversity, 0)
      .Positive("measurement_region_scale", measurement_region_scale);
}

void CovariantOptions::Check() const {
  const OptionsCheck check("CovariantOptions");
  check.AtLeast("first_octave", first_octave, -3)
      .That(num_octaves == -1 || num_octaves >= 1, "num_octaves",
            "must be -1 (as many as fit) or >= 1, got " + std::to_string(num_octaves))
      .AtLeast("octave_resolution", octave_resolution, 1)
      .Positive("base_scale", base_scale)
      .AtLeast("harris_peak_threshold", harris_peak_threshold, 0)
      .AtLeast("hessian_peak_threshold", hessian_peak_threshold, 0)
      .Positive("edge_threshold", edge_threshold)
      .AtLeast("laplacian_peak_threshold", laplacian_peak_threshold, 0)
      .AtLeast("max_orientations", max_orientations, 1)
      .AtLeast("boundary_margin_px", boundary_margin_px, 0);
}

void DescriptorOptions::Check() const {
  const OptionsCheck check("DescriptorOptions");
  check.AtLeast("patch_resolution", patch_resolution, 4)
      .Positive("patch_extent", patch_extent)
      .AtLeast("patch_smoothing", patch_smoothing, 0)
      .That(clip_threshold > 0 && clip_threshold <= 1, "clip_threshold",
            "must be in (0, 1], got " + FormatOptionNumber(clip_threshold));
}

void FeatureOptions::Check() const {
  dog.Check();
  mser.Check();
  covariant.Check();
  descriptor.Check();
  OptionsCheck("FeatureOptions").AtLeast("max_features_per_detector", max_features_per_detector, 0);
}

}  // namespace robotd::perception
