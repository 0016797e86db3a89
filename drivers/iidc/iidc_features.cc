#include "drivers/iidc/iidc_features.h"

#include <algorithm>

#include "core/enum_names.h"
#include "drivers/iidc/internal/text.h"

namespace robotd::drivers {

using iidc_internal::FormatNumber;
using iidc_internal::JoinNames;

std::string ControlName(IidcControl control) {
  static constexpr EnumName<IidcControl> kNames[] = {{IidcControl::kManual, "manual"},
                                                     {IidcControl::kAuto, "auto"},
                                                     {IidcControl::kOnePush, "one_push"},
                                                     {IidcControl::kOff, "off"}};
  return NameIn(kNames, control);
}

const IidcFeatureInfo* FindAvailableFeature(const std::vector<IidcFeatureInfo>& features, IidcFeature id) {
  for (const IidcFeatureInfo& f : features) {
    if (f.id == id && f.available) return &f;
  }
  return nullptr;
}

void ValidateFeatureSetting(const IidcFeatureSetting& setting, const std::vector<IidcFeatureInfo>& features,
                            const std::string& model) {
  const std::string name = FeatureName(setting.feature);
  const IidcFeatureInfo* info = FindAvailableFeature(features, setting.feature);
  if (info == nullptr) {
    std::vector<IidcFeature> available;
    for (const auto& f : features) {
      if (f.available) available.push_back(f.id);
    }
    throw DriverError("iidc", "feature " + name + " is not available on " + model +
                                  "; available: " + JoinNames(available, FeatureName));
  }
  auto offers = [&](IidcFeatureMode mode) {
    return std::find(info->modes.begin(), info->modes.end(), mode) != info->modes.end();
  };
  const std::string modes = JoinNames(info->modes, FeatureModeName);
  switch (setting.control) {
    case IidcControl::kOff:
      if (!info->on_off_capable) throw DriverError("iidc", "feature " + name + " cannot be switched off");
      return;
    case IidcControl::kAuto:
      if (!offers(IidcFeatureMode::kAuto))
        throw DriverError("iidc", name + " has no auto mode; modes: " + modes);
      return;
    case IidcControl::kOnePush:
      if (!offers(IidcFeatureMode::kOnePushAuto)) {
        throw DriverError("iidc", name + " has no one_push mode; modes: " + modes);
      }
      return;
    case IidcControl::kManual:
      break;
  }
  // Cameras that list no modes still take values.
  if (!info->modes.empty() && !offers(IidcFeatureMode::kManual)) {
    throw DriverError("iidc", name + " has no manual mode; modes: " + modes);
  }
  const std::string range = "[" + std::to_string(info->min) + ", " + std::to_string(info->max) + "]";
  auto check = [&](const char* what, uint32_t value) {
    if (value < info->min || value > info->max) {
      throw DriverError("iidc", name + " " + what + " " + std::to_string(value) +
                                    " is outside the camera's range " + range);
    }
  };
  if (setting.feature == IidcFeature::kWhiteBalance && setting.bu && setting.rv) {
    check("bu", *setting.bu);
    check("rv", *setting.rv);
  } else if (setting.absolute) {
    if (!info->absolute_capable)
      throw DriverError("iidc", name + " has no absolute control; give a raw `value`");
    if (*setting.absolute < info->absolute_min || *setting.absolute > info->absolute_max) {
      throw DriverError("iidc", name + " absolute " + FormatNumber(*setting.absolute) +
                                    " is outside the camera's range [" + FormatNumber(info->absolute_min) +
                                    ", " + FormatNumber(info->absolute_max) + "]");
    }
  } else if (setting.value) {
    check("value", *setting.value);
  } else {
    throw DriverError("iidc", name + ": manual control needs a value");
  }
}

}  // namespace robotd::drivers
