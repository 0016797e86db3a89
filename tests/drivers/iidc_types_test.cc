#include "drivers/iidc/iidc_types.h"

#include <gtest/gtest.h>

namespace robotd::drivers {
namespace iidc_types_test {

TEST(IidcTypesTest, NamesAndRatesRoundTrip) {
  for (const auto& mode : IidcModes()) EXPECT_EQ(IidcModeByName(mode.name), mode.mode);
  for (IidcFeature f : AllFeatures()) EXPECT_EQ(FeatureByName(FeatureName(f)), f);
  EXPECT_EQ(FramerateHz(IidcFramerate::k1_875), 1.875);
  EXPECT_EQ(FramerateHz(IidcFramerate::k240), 240);
  EXPECT_EQ(FramerateFromHz(7.5), IidcFramerate::k7_5);
  EXPECT_FALSE(FramerateFromHz(25));
  EXPECT_EQ(GuidText(0x0800460200060121ULL), "0800460200060121");
  EXPECT_EQ(Describe(IidcVideoMode::k640x480Yuv422).layout, PixelLayout::kUyvy);
  EXPECT_FALSE(Describe(IidcVideoMode::kFormat7_0).layout);
}

}  // namespace iidc_types_test
}  // namespace robotd::drivers
