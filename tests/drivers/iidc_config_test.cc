#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <functional>

#include "drivers/iidc/iidc_camera.h"
#include "support/error_of.h"

namespace robotd::drivers {
namespace iidc_config_test {
using ::robotd::test_support::ErrorOf;

using ::testing::HasSubstr;

TEST(IidcCameraOptionsTest, ReadsTheConfiguration) {
  auto doc = ConfigDocument::Parse(R"(
[camera]
guid = "0x0800460200060121"
video_mode = "320x240_yuv422"
rate_hz = 15
iso_speed = 200
dma_buffers = 8
color = "gray"
yuv_range = "video"
allow_bus_reset = false
stall_timeout_s = 3
features.shutter = { control = "manual", value = 400 }
features.gain = { control = "manual", absolute = 6.5 }
features.white_balance = { control = "manual", bu = 80, rv = 90 }
features.focus = { control = "auto" }
)",
                                   "hardware.toml");
  const IidcCameraOptions options = ReadIidcCameraOptions(doc.Root().Section("camera"));
  doc.RejectUnknownKeys();
  EXPECT_EQ(options.guid, 0x0800460200060121ULL);
  EXPECT_EQ(options.video_mode, IidcVideoMode::k320x240Yuv422);
  EXPECT_EQ(options.framerate, IidcFramerate::k15);
  EXPECT_EQ(options.iso_speed_mbps, 200);
  EXPECT_EQ(options.dma_buffers, 8);
  EXPECT_EQ(options.color, OutputColor::kGray);
  EXPECT_EQ(options.yuv_range, YuvRange::kVideo);
  EXPECT_FALSE(options.allow_bus_reset);
  EXPECT_EQ(options.stall_timeout.count(), 3);
  ASSERT_EQ(options.features.size(), 4u);
  // Read in libdc1394's feature order.
  EXPECT_EQ(options.features[0].feature, IidcFeature::kWhiteBalance);
  EXPECT_EQ(options.features[0].bu, 80u);
  EXPECT_EQ(options.features[1].feature, IidcFeature::kShutter);
  EXPECT_EQ(options.features[1].value, 400u);
  EXPECT_EQ(options.features[2].absolute, 6.5);
  EXPECT_EQ(options.features[3].control, IidcControl::kAuto);

  auto defaults = ConfigDocument::Parse("[camera]\n", "hardware.toml");
  const IidcCameraOptions d = ReadIidcCameraOptions(defaults.Root().Section("camera"));
  EXPECT_FALSE(d.guid);
  EXPECT_EQ(d.video_mode, IidcVideoMode::k640x480Yuv422);
  EXPECT_EQ(d.framerate, IidcFramerate::k30);
  EXPECT_EQ(d.iso_speed_mbps, 400);
}

TEST(IidcCameraOptionsTest, ConfigErrorsNameTheKey) {
  auto error_of = [](const std::string& body) {
    auto doc = ConfigDocument::Parse("[camera]\n" + body, "hardware.toml");
    return ErrorOf([&] {
      ReadIidcCameraOptions(doc.Root().Section("camera"));
      doc.RejectUnknownKeys();
    });
  };
  EXPECT_THAT(error_of("rate_hz = 20\n"), HasSubstr("camera.rate_hz"));
  EXPECT_THAT(error_of("rate_hz = 20\n"), HasSubstr("1.875, 3.75, 7.5, 15, 30, 60, 120, 240"));
  EXPECT_THAT(error_of("guid = \"xyz\"\n"), HasSubstr("camera.guid"));
  EXPECT_THAT(error_of("video_mode = \"640x480_mono16\"\n"), HasSubstr("camera.video_mode"));
  EXPECT_THAT(error_of("iso_speed = 300\n"), HasSubstr("camera.iso_speed"));
  EXPECT_THAT(error_of("features.zoom = { control = \"auto\", value = 3 }\n"),
              HasSubstr("camera.features.zoom"));
  EXPECT_THAT(error_of("features.gain = { control = \"manual\" }\n"),
              HasSubstr("camera.features.gain.value"));
  EXPECT_THAT(error_of("features.white_balance = { bu = 3 }\n"),
              HasSubstr("camera.features.white_balance.rv"));
  EXPECT_THAT(error_of("features.zooom = { control = \"auto\" }\n"), HasSubstr("zooom"));
  EXPECT_THAT(error_of("rate_hz = 30\n"), HasSubstr("(no error)"));
}

}  // namespace iidc_config_test
}  // namespace robotd::drivers
