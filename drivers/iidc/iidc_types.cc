#include "drivers/iidc/iidc_types.h"

#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "core/enum_names.h"

namespace robotd::drivers {

const std::vector<IidcModeDescription>& IidcModes() {
  using L = PixelLayout;
  using M = IidcVideoMode;
  static const std::vector<IidcModeDescription> modes = {
      {M::k160x120Yuv444, "160x120_yuv444", 160, 120, L::kYuv444Uyv},
      {M::k320x240Yuv422, "320x240_yuv422", 320, 240, L::kUyvy},
      {M::k640x480Yuv411, "640x480_yuv411", 640, 480, L::kYuv411Uyyvyy},
      {M::k640x480Yuv422, "640x480_yuv422", 640, 480, L::kUyvy},
      {M::k640x480Rgb8, "640x480_rgb8", 640, 480, L::kRgb24},
      {M::k640x480Mono8, "640x480_mono8", 640, 480, L::kGray8},
      {M::k640x480Mono16, "640x480_mono16", 640, 480, std::nullopt},
      {M::k800x600Yuv422, "800x600_yuv422", 800, 600, L::kUyvy},
      {M::k800x600Rgb8, "800x600_rgb8", 800, 600, L::kRgb24},
      {M::k800x600Mono8, "800x600_mono8", 800, 600, L::kGray8},
      {M::k1024x768Yuv422, "1024x768_yuv422", 1024, 768, L::kUyvy},
      {M::k1024x768Rgb8, "1024x768_rgb8", 1024, 768, L::kRgb24},
      {M::k1024x768Mono8, "1024x768_mono8", 1024, 768, L::kGray8},
      {M::k800x600Mono16, "800x600_mono16", 800, 600, std::nullopt},
      {M::k1024x768Mono16, "1024x768_mono16", 1024, 768, std::nullopt},
      {M::k1280x960Yuv422, "1280x960_yuv422", 1280, 960, L::kUyvy},
      {M::k1280x960Rgb8, "1280x960_rgb8", 1280, 960, L::kRgb24},
      {M::k1280x960Mono8, "1280x960_mono8", 1280, 960, L::kGray8},
      {M::k1600x1200Yuv422, "1600x1200_yuv422", 1600, 1200, L::kUyvy},
      {M::k1600x1200Rgb8, "1600x1200_rgb8", 1600, 1200, L::kRgb24},
      {M::k1600x1200Mono8, "1600x1200_mono8", 1600, 1200, L::kGray8},
      {M::k1280x960Mono16, "1280x960_mono16", 1280, 960, std::nullopt},
      {M::k1600x1200Mono16, "1600x1200_mono16", 1600, 1200, std::nullopt},
      {M::kExif, "exif", 0, 0, std::nullopt},
      {M::kFormat7_0, "format7_0", 0, 0, std::nullopt},
      {M::kFormat7_1, "format7_1", 0, 0, std::nullopt},
      {M::kFormat7_2, "format7_2", 0, 0, std::nullopt},
      {M::kFormat7_3, "format7_3", 0, 0, std::nullopt},
      {M::kFormat7_4, "format7_4", 0, 0, std::nullopt},
      {M::kFormat7_5, "format7_5", 0, 0, std::nullopt},
      {M::kFormat7_6, "format7_6", 0, 0, std::nullopt},
      {M::kFormat7_7, "format7_7", 0, 0, std::nullopt},
  };
  return modes;
}

const IidcModeDescription& Describe(IidcVideoMode mode) {
  for (const auto& d : IidcModes()) {
    if (d.mode == mode) return d;
  }
  throw std::out_of_range("unknown IIDC video mode " + std::to_string(static_cast<int>(mode)));
}

std::optional<IidcVideoMode> IidcModeByName(const std::string& name) {
  for (const auto& d : IidcModes()) {
    if (d.name == name) return d.mode;
  }
  return std::nullopt;
}

std::vector<std::string> IidcModeNames() {
  std::vector<std::string> names;
  for (const auto& d : IidcModes()) names.push_back(d.name);
  return names;
}

double FramerateHz(IidcFramerate rate) {
  // IIDC rates double from 1.875 frames/s (enum order).
  return 1.875 * std::pow(2.0, static_cast<int>(rate) - static_cast<int>(IidcFramerate::k1_875));
}

std::vector<IidcFramerate> AllFramerates() {
  std::vector<IidcFramerate> rates;
  for (int r = static_cast<int>(IidcFramerate::k1_875); r <= static_cast<int>(IidcFramerate::k240); ++r) {
    rates.push_back(static_cast<IidcFramerate>(r));
  }
  return rates;
}

std::optional<IidcFramerate> FramerateFromHz(double hz) {
  for (IidcFramerate rate : AllFramerates()) {
    if (std::abs(FramerateHz(rate) - hz) < 1e-6) return rate;
  }
  return std::nullopt;
}

std::string FramerateName(IidcFramerate rate) {
  char text[16];
  std::snprintf(text, sizeof text, "%g", FramerateHz(rate));
  return text;
}

namespace {
const char* const kFeatureNames[] = {
    "brightness", "exposure",       "sharpness",     "white_balance",  "hue",   "saturation",
    "gamma",      "shutter",        "gain",          "iris",           "focus", "temperature",
    "trigger",    "trigger_delay",  "white_shading", "frame_rate",     "zoom",  "pan",
    "tilt",       "optical_filter", "capture_size",  "capture_quality"};
}  // namespace

std::vector<IidcFeature> AllFeatures() {
  std::vector<IidcFeature> features;
  for (int f = static_cast<int>(IidcFeature::kBrightness);
       f <= static_cast<int>(IidcFeature::kCaptureQuality); ++f) {
    features.push_back(static_cast<IidcFeature>(f));
  }
  return features;
}

std::string FeatureName(IidcFeature feature) {
  return kFeatureNames[static_cast<int>(feature) - static_cast<int>(IidcFeature::kBrightness)];
}

std::optional<IidcFeature> FeatureByName(const std::string& name) {
  for (IidcFeature f : AllFeatures()) {
    if (FeatureName(f) == name) return f;
  }
  return std::nullopt;
}

std::string FeatureModeName(IidcFeatureMode mode) {
  static constexpr EnumName<IidcFeatureMode> kNames[] = {{IidcFeatureMode::kManual, "manual"},
                                                         {IidcFeatureMode::kAuto, "auto"},
                                                         {IidcFeatureMode::kOnePushAuto, "one_push"}};
  return NameIn(kNames, mode);
}

std::string GuidText(uint64_t guid) {
  char text[24];
  std::snprintf(text, sizeof text, "%016llx", static_cast<unsigned long long>(guid));
  return text;
}

}  // namespace robotd::drivers
