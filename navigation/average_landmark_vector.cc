#include "navigation/average_landmark_vector.h"

#include <fmt/format.h>

#include <cmath>
#include <stdexcept>
#include <vector>

#include "core/binary_format.h"
#include "core/enum_names.h"

namespace robotd::navigation {

namespace {
constexpr EnumName<ElevationFilter> kElevationFilterNames[] = {{ElevationFilter::kFull, "full"},
                                                               {ElevationFilter::kLowerHalf, "lower"},
                                                               {ElevationFilter::kUpperHalf, "upper"},
                                                               {ElevationFilter::kAroundHorizon, "band"}};
}  // namespace

std::string_view ElevationFilterName(ElevationFilter filter) {
  return NameIn(kElevationFilterNames, filter, "?");
}

ElevationFilter ParseElevationFilter(std::string_view name) {
  if (const auto filter = ValueIn(kElevationFilterNames, name)) return *filter;
  throw std::invalid_argument(
      fmt::format("elevation filter: unknown \"{}\" (full, lower, upper, band)", name));
}

void AlvOptions::Check() const {
  if (!(band_half_width_rad > 0 && band_half_width_rad <= M_PI / 2)) {
    throw std::invalid_argument(
        fmt::format("AlvOptions.band_half_width_rad: must be in (0, pi/2], got {}", band_half_width_rad));
  }
  if (!(bearing_bin_rad >= 0 && bearing_bin_rad <= M_PI / 4)) {
    throw std::invalid_argument(
        fmt::format("AlvOptions.bearing_bin_rad: must be in [0, pi/4], got {}", bearing_bin_rad));
  }
  if (min_features < 1) {
    throw std::invalid_argument(fmt::format("AlvOptions.min_features: must be >= 1, got {}", min_features));
  }
}

bool PassesElevationFilter(const PlaceFeature& feature, const AlvOptions& options) {
  switch (options.filter) {
    case ElevationFilter::kFull:
      return true;
    case ElevationFilter::kLowerHalf:
      return feature.elevation_rad < 0;
    case ElevationFilter::kUpperHalf:
      return feature.elevation_rad > 0;
    case ElevationFilter::kAroundHorizon:
      return std::abs(feature.elevation_rad) <= options.band_half_width_rad;
  }
  return false;
}

AverageLandmarkVector ComputeAlv(const PlaceSignature& signature, const AlvOptions& options) {
  options.Check();
  AverageLandmarkVector alv;
  double sum_x = 0, sum_y = 0;
  int landmarks = 0;
  std::vector<bool> occupied;
  const int bins =
      options.bearing_bin_rad > 0 ? static_cast<int>(std::ceil(2 * M_PI / options.bearing_bin_rad)) : 0;
  if (bins > 0) occupied.assign(bins, false);
  for (const PlaceFeature& feature : signature.features) {
    if (!PassesElevationFilter(feature, options)) continue;
    ++alv.feature_count;
    if (bins > 0) {
      const int bin =
          std::min(bins - 1, static_cast<int>((WrapAngle(feature.bearing_rad) + M_PI) / (2 * M_PI) * bins));
      occupied[bin] = true;
      continue;
    }
    // eq. 4.1 with the feature's direction only (no depth; ch. 4.3.3: vectors normalised to 1),
    // x and z of the thesis' cylinder point = the floor plane (flat-world assumption, ch. 4.1).
    sum_x += std::cos(feature.bearing_rad);
    sum_y += std::sin(feature.bearing_rad);
    ++landmarks;
  }
  for (int bin = 0; bin < bins; ++bin) {
    if (!occupied[bin]) continue;
    const double centre = -M_PI + (bin + 0.5) * 2 * M_PI / bins;
    sum_x += std::cos(centre);
    sum_y += std::sin(centre);
    ++landmarks;
  }
  if (landmarks > 0) alv.vector = {sum_x / landmarks, sum_y / landmarks};
  return alv;
}

cv::Vec2d Rotated(const cv::Vec2d& vector, double yaw_rad) {
  const double c = std::cos(yaw_rad), s = std::sin(yaw_rad);
  return {c * vector[0] - s * vector[1], s * vector[0] + c * vector[1]};
}

std::string_view AlignmentSourceName(AlignmentSource source) {
  return source == AlignmentSource::kHeading ? "heading" : "visual_compass";
}

namespace {
constexpr uint32_t kHomeAlvTag = 0x564c4148;  // "HALV"
constexpr uint32_t kHomeAlvVersion = 1;       // this session's first format
}  // namespace

std::string HomeAlv::Encode() const {
  BinaryWriter writer;
  writer.Put<uint32_t>(kHomeAlvTag);
  writer.Put<uint32_t>(kHomeAlvVersion);
  writer.Put<double>(alv.vector[0]);
  writer.Put<double>(alv.vector[1]);
  writer.Put<int32_t>(alv.feature_count);
  writer.Put<double>(heading_rad);
  writer.Put<uint8_t>(static_cast<uint8_t>(options.filter));
  writer.Put<double>(options.band_half_width_rad);
  writer.Put<int32_t>(options.min_features);
  writer.Put<double>(options.bearing_bin_rad);
  return writer.bytes();
}

HomeAlv HomeAlv::Decode(std::string_view bytes, const std::string& source) {
  BinaryReader reader(bytes, source);
  if (reader.Get<uint32_t>() != kHomeAlvTag) reader.Fail("not a home ALV record");
  const uint32_t version = reader.Get<uint32_t>();
  if (version != kHomeAlvVersion)
    reader.Fail(fmt::format("home ALV record version {} (expected {})", version, kHomeAlvVersion));
  HomeAlv home;
  home.alv.vector[0] = reader.Get<double>();
  home.alv.vector[1] = reader.Get<double>();
  home.alv.feature_count = reader.Get<int32_t>();
  home.heading_rad = reader.Get<double>();
  const uint8_t filter = reader.Get<uint8_t>();
  if (filter > static_cast<uint8_t>(ElevationFilter::kAroundHorizon))
    reader.Fail("home ALV record: bad filter");
  home.options.filter = static_cast<ElevationFilter>(filter);
  home.options.band_half_width_rad = reader.Get<double>();
  home.options.min_features = reader.Get<int32_t>();
  home.options.bearing_bin_rad = reader.Get<double>();
  if (reader.remaining() != 0) reader.Fail("home ALV record: trailing bytes");
  try {
    home.options.Check();
  } catch (const std::invalid_argument& error) {
    reader.Fail(error.what());
  }
  return home;
}

HomeAlv MakeHomeAlv(const PlaceSignature& home, double heading_rad, const AlvOptions& options) {
  return HomeAlv{ComputeAlv(home, options), heading_rad, options};
}

HomeVector ComputeHomeVector(const AverageLandmarkVector& current, const HomeAlv& home,
                             const Alignment& alignment) {
  // Rotation of each panorama's frame into the common one: the world (heading) or the home
  // panorama's frame (visual compass). In the current robot frame eq. 4.3 reads
  //   H = ALV_cur - R(home_offset - current_offset) ALV_home.
  const double current_offset = alignment.yaw_rad;
  const double home_offset = alignment.source == AlignmentSource::kHeading ? home.heading_rad : 0.0;
  HomeVector vector;
  vector.robot_frame = current.vector - Rotated(home.alv.vector, home_offset - current_offset);
  return vector;
}

}  // namespace robotd::navigation
