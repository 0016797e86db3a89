#include "drivers/iidc/iidc_features.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "tests/drivers/support/iidc_fake_bus.h"

namespace robotd::drivers {
namespace iidc_features_test {

using ::testing::HasSubstr;

constexpr auto Feature = fakes::FakeFeature;

std::string Problem(const IidcFeatureSetting& setting, const std::vector<IidcFeatureInfo>& features) {
  try {
    ValidateFeatureSetting(setting, features, "TestCam");
  } catch (const DriverError& e) {
    return e.what();
  }
  return "";
}

TEST(IidcFeaturesTest, AcceptsWhatTheCameraOffers) {
  IidcFeatureInfo gain =
      Feature(IidcFeature::kGain, 0, 18, {IidcFeatureMode::kManual, IidcFeatureMode::kAuto});
  gain.absolute_capable = true;
  gain.absolute_min = -3;
  gain.absolute_max = 12;
  const std::vector<IidcFeatureInfo> features = {gain, Feature(IidcFeature::kWhiteBalance, 0, 255, {})};
  EXPECT_EQ(Problem({IidcFeature::kGain, IidcControl::kManual, 18u, {}, {}, {}}, features), "");
  EXPECT_EQ(Problem({IidcFeature::kGain, IidcControl::kManual, {}, -3.0, {}, {}}, features), "");
  EXPECT_EQ(Problem({IidcFeature::kGain, IidcControl::kAuto, {}, {}, {}, {}}, features), "");
  // A feature that lists no modes still takes manual values.
  EXPECT_EQ(Problem({IidcFeature::kWhiteBalance, IidcControl::kManual, {}, {}, 0u, 255u}, features), "");
  EXPECT_EQ(FindAvailableFeature(features, IidcFeature::kGain)->max, 18u);
  EXPECT_EQ(FindAvailableFeature(features, IidcFeature::kZoom), nullptr);
}

TEST(IidcFeaturesTest, NamesWhatIsWrong) {
  IidcFeatureInfo hidden = Feature(IidcFeature::kZoom, 0, 10, {IidcFeatureMode::kManual});
  hidden.available = false;
  const std::vector<IidcFeatureInfo> features = {
      Feature(IidcFeature::kGain, 0, 18, {IidcFeatureMode::kManual}), hidden};
  EXPECT_THAT(Problem({IidcFeature::kZoom, IidcControl::kManual, 1u, {}, {}, {}}, features),
              HasSubstr("zoom is not available on TestCam; available: gain"));
  EXPECT_THAT(Problem({IidcFeature::kGain, IidcControl::kManual, 19u, {}, {}, {}}, features),
              HasSubstr("gain value 19 is outside the camera's range [0, 18]"));
  EXPECT_THAT(Problem({IidcFeature::kGain, IidcControl::kOnePush, {}, {}, {}, {}}, features),
              HasSubstr("gain has no one_push mode; modes: manual"));
  EXPECT_THAT(Problem({IidcFeature::kGain, IidcControl::kManual, {}, {}, {}, {}}, features),
              HasSubstr("manual control needs a value"));
  EXPECT_EQ(ControlName(IidcControl::kOnePush), "one_push");
}

}  // namespace iidc_features_test
}  // namespace robotd::drivers
