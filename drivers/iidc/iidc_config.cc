// Reading IidcCameraOptions from the [camera] section.
#include <algorithm>

#include "core/options_check.h"
#include "drivers/iidc/iidc_camera.h"
#include "drivers/iidc/internal/text.h"

namespace robotd::drivers {
namespace {

constexpr uint32_t kMaxFeatureValue = 0xFFF;  // IIDC feature value fields are 12 bits

std::optional<uint64_t> ParseGuid(std::string text) {
  if (text.rfind("0x", 0) == 0 || text.rfind("0X", 0) == 0) text = text.substr(2);
  if (text.empty() || text.size() > 16) return std::nullopt;
  uint64_t guid = 0;
  for (char c : text) {
    int digit = -1;
    if (c >= '0' && c <= '9') digit = c - '0';
    if (c >= 'a' && c <= 'f') digit = c - 'a' + 10;
    if (c >= 'A' && c <= 'F') digit = c - 'A' + 10;
    if (digit < 0) return std::nullopt;
    guid = guid << 4 | static_cast<uint64_t>(digit);
  }
  return guid;
}

}  // namespace

using iidc_internal::JoinNames;

void IidcCameraOptions::Check() const {
  const OptionsCheck check("IidcCameraOptions");
  check
      .That(iso_speed_mbps == 100 || iso_speed_mbps == 200 || iso_speed_mbps == 400 ||
                iso_speed_mbps == 800 || iso_speed_mbps == 1600 || iso_speed_mbps == 3200,
            "iso_speed_mbps",
            "must be one of 100, 200, 400, 800, 1600, 3200, got " + std::to_string(iso_speed_mbps))
      .InRange("dma_buffers", dma_buffers, 2, 64)
      .AtLeast("bus_reset_settle", bus_reset_settle.count(), 0)
      .InRange("stall_timeout", stall_timeout.count(), 0.1, 60)
      .InRange("reconnect_interval", reconnect_interval.count(), 0.1, 60)
      .InRange("timestamp_offset", timestamp_offset.count(), -1, 1);
}

IidcCameraOptions ReadIidcCameraOptions(ConfigSection section) {
  IidcCameraOptions options;
  if (section.Has("guid")) {
    options.guid = ParseGuid(section.String("guid", ""));
    if (!options.guid) section.Fail("guid", "must be up to 16 hex digits, e.g. \"0800460200060121\"");
  }
  std::vector<std::string> convertible;
  for (const auto& d : IidcModes()) {
    if (d.layout) convertible.push_back(d.name);
  }
  options.video_mode =
      *IidcModeByName(section.Choice("video_mode", Describe(options.video_mode).name, convertible));
  const double rate_hz = section.Number("rate_hz", FramerateHz(options.framerate), 1.875, 240);
  const auto rate = FramerateFromHz(rate_hz);
  if (!rate) {
    section.Fail("rate_hz", "IIDC rates are " + JoinNames(AllFramerates(), FramerateName) + " frames/s");
  }
  options.framerate = *rate;
  options.iso_speed_mbps = static_cast<int>(section.Integer("iso_speed", options.iso_speed_mbps, 100, 3200));
  static const std::vector<int> kIsoSpeeds = {100, 200, 400, 800, 1600, 3200};
  if (std::find(kIsoSpeeds.begin(), kIsoSpeeds.end(), options.iso_speed_mbps) == kIsoSpeeds.end()) {
    section.Fail("iso_speed", "must be 100, 200, 400, 800, 1600 or 3200 (Mbit/s)");
  }
  options.dma_buffers = static_cast<int>(section.Integer("dma_buffers", options.dma_buffers, 2, 64));
  options.color =
      section.Choice("color", "bgr", {"bgr", "gray"}) == "gray" ? OutputColor::kGray : OutputColor::kBgr;
  options.yuv_range =
      section.Choice("yuv_range", "full", {"full", "video"}) == "video" ? YuvRange::kVideo : YuvRange::kFull;
  options.reset_camera_on_open = section.Bool("reset_camera_on_open", options.reset_camera_on_open);
  options.allow_bus_reset = section.Bool("allow_bus_reset", options.allow_bus_reset);
  options.stall_timeout = section.Duration("stall_timeout_s", options.stall_timeout, 0.1, 60);
  options.reconnect_interval = section.Duration("reconnect_interval_s", options.reconnect_interval, 0.1, 60);
  options.timestamp_offset = section.Duration("timestamp_offset_s", options.timestamp_offset, -1, 1);

  ConfigSection features = section.Section("features");
  for (IidcFeature feature : AllFeatures()) {
    const std::string name = FeatureName(feature);
    if (!features.Has(name)) continue;
    ConfigSection table = features.Section(name);
    IidcFeatureSetting setting;
    setting.feature = feature;
    const std::string control = table.Choice("control", "manual", {"manual", "auto", "one_push", "off"});
    setting.control = control == "auto"       ? IidcControl::kAuto
                      : control == "one_push" ? IidcControl::kOnePush
                      : control == "off"      ? IidcControl::kOff
                                              : IidcControl::kManual;
    if (table.Has("value"))
      setting.value = static_cast<uint32_t>(table.Integer("value", 0, 0, kMaxFeatureValue));
    if (table.Has("absolute")) setting.absolute = table.Number("absolute", 0, -1e9, 1e9);
    if (table.Has("bu")) setting.bu = static_cast<uint32_t>(table.Integer("bu", 0, 0, kMaxFeatureValue));
    if (table.Has("rv")) setting.rv = static_cast<uint32_t>(table.Integer("rv", 0, 0, kMaxFeatureValue));
    const bool any_value = setting.value || setting.absolute || setting.bu || setting.rv;
    if (setting.control != IidcControl::kManual) {
      if (any_value) table.Fail("control", "a value is only used with control = \"manual\"");
    } else if (feature == IidcFeature::kWhiteBalance) {
      if (!setting.bu || !setting.rv || setting.value || setting.absolute) {
        table.Fail(setting.bu ? "rv" : "bu", "manual white balance takes `bu` and `rv` (and nothing else)");
      }
    } else {
      if (setting.bu || setting.rv) table.Fail(setting.bu ? "bu" : "rv", "only white_balance takes bu/rv");
      if (setting.value.has_value() == setting.absolute.has_value()) {
        table.Fail("value", "manual control takes exactly one of `value` (raw) or `absolute`");
      }
    }
    options.features.push_back(setting);
  }
  return CheckedOptions(section, options);
}

}  // namespace robotd::drivers
