#include "perception/features/feature_options_file.h"

#include <stdexcept>
#include <type_traits>
#include <vector>

#include "core/options_check.h"

namespace robotd::perception {
namespace {

// Every stored field of FeatureOptions, in file order, for the writer, the reader and the
// comparison alike: one list, so they cannot drift apart. `dog.first_octave_scale` follows them
// (it was added last, object database format 3).
template <typename Options, typename Field>
void StoredFeatureOptions(Options& o, Field&& field) {
  field("dog.octave_layers", o.dog.octave_layers);
  field("dog.contrast_threshold", o.dog.contrast_threshold);
  field("dog.edge_threshold", o.dog.edge_threshold);
  field("dog.sigma", o.dog.sigma);
  field("mser.delta", o.mser.delta);
  field("mser.min_area_px", o.mser.min_area_px);
  field("mser.max_area_fraction", o.mser.max_area_fraction);
  field("mser.max_variation", o.mser.max_variation);
  field("mser.min_diversity", o.mser.min_diversity);
  field("mser.measurement_region_scale", o.mser.measurement_region_scale);
  field("covariant.first_octave", o.covariant.first_octave);
  field("covariant.num_octaves", o.covariant.num_octaves);
  field("covariant.octave_resolution", o.covariant.octave_resolution);
  field("covariant.base_scale", o.covariant.base_scale);
  field("covariant.harris_peak_threshold", o.covariant.harris_peak_threshold);
  field("covariant.hessian_peak_threshold", o.covariant.hessian_peak_threshold);
  field("covariant.edge_threshold", o.covariant.edge_threshold);
  field("covariant.laplacian_peak_threshold", o.covariant.laplacian_peak_threshold);
  field("covariant.max_orientations", o.covariant.max_orientations);
  field("covariant.boundary_margin_px", o.covariant.boundary_margin_px);
  field("descriptor.patch_resolution", o.descriptor.patch_resolution);
  field("descriptor.patch_extent", o.descriptor.patch_extent);
  field("descriptor.patch_smoothing", o.descriptor.patch_smoothing);
  field("descriptor.clip_threshold", o.descriptor.clip_threshold);
  field("max_features_per_detector", o.max_features_per_detector);
}

// The files store int32, float64 and float32 fields: a type outside those would change the format.
template <typename T>
constexpr void CheckStoredType() {
  static_assert(std::is_same_v<T, int32_t> || std::is_same_v<T, double> || std::is_same_v<T, float>,
                "a stored feature option must be int32_t, double or float");
}

}  // namespace

FeatureOptions FeatureOptionsBeforeFirstOctaveWasStored() {
  FeatureOptions options;
  options.dog.first_octave_scale = 2;  // OpenCV's only mode then
  return options;
}

void WriteFeatureOptions(BinaryWriter& writer, const FeatureOptions& options) {
  StoredFeatureOptions(options, [&](const char*, const auto& value) {
    using T = std::remove_cvref_t<decltype(value)>;
    CheckStoredType<T>();
    writer.Put<T>(value);
  });
  writer.Put(options.dog.first_octave_scale);
}

FeatureOptions ReadFeatureOptions(BinaryReader& reader, bool with_first_octave_scale) {
  FeatureOptions options;
  StoredFeatureOptions(options, [&](const char*, auto& value) {
    using T = std::remove_cvref_t<decltype(value)>;
    CheckStoredType<T>();
    value = reader.Get<T>();
  });
  options.dog.first_octave_scale = with_first_octave_scale
                                       ? reader.Get<double>()
                                       : FeatureOptionsBeforeFirstOctaveWasStored().dog.first_octave_scale;
  try {
    options.Check();
  } catch (const std::invalid_argument& error) {
    reader.Fail(std::string("stored feature options: ") + error.what());
  }
  return options;
}

std::string FeatureOptionsDifference(const FeatureOptions& a, const FeatureOptions& b) {
  std::string difference;
  auto compare = [&](const char* name, double left, double right) {
    if (difference.empty() && left != right)
      difference =
          std::string(name) + ": " + FormatOptionNumber(left) + " against " + FormatOptionNumber(right);
  };
  // Every stored type converts to double exactly; walk b's values alongside a's fields.
  std::vector<double> right;
  StoredFeatureOptions(b,
                       [&](const char*, const auto& value) { right.push_back(static_cast<double>(value)); });
  size_t index = 0;
  StoredFeatureOptions(a, [&](const char* name, const auto& value) {
    compare(name, static_cast<double>(value), right[index++]);
  });
  compare("dog.first_octave_scale", a.dog.first_octave_scale, b.dog.first_octave_scale);
  return difference;
}

}  // namespace robotd::perception
