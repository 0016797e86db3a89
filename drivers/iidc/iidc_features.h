#pragma once
// What the configuration asks of one IIDC camera feature, and the check of that request against
// what the camera reports (dc1394_feature_get_all), so that nothing is half applied.
#include <optional>
#include <string>
#include <vector>

#include "drivers/iidc/iidc_types.h"

namespace robotd::drivers {

enum class IidcControl { kManual, kAuto, kOnePush, kOff };
std::string ControlName(IidcControl control);  // "manual", "auto", "one_push", "off"

struct IidcFeatureSetting {
  IidcFeature feature = IidcFeature::kShutter;
  IidcControl control = IidcControl::kManual;
  std::optional<uint32_t> value;   // manual: the raw register value, within the camera's min..max
  std::optional<double> absolute;  // manual: absolute units (s for shutter, dB for gain), if supported
  std::optional<uint32_t> bu, rv;  // manual white balance: the B/U and R/V values
};

// The feature's description if the camera has it, else nullptr.
const IidcFeatureInfo* FindAvailableFeature(const std::vector<IidcFeatureInfo>& features, IidcFeature id);

// Throws DriverError (naming the feature, the camera `model` and what it offers instead) unless
// the camera can do what `setting` asks: the feature exists, the control mode is offered, values
// are within the camera's ranges.
void ValidateFeatureSetting(const IidcFeatureSetting& setting, const std::vector<IidcFeatureInfo>& features,
                            const std::string& model);

}  // namespace robotd::drivers
