#include "drivers/image_conversion.h"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>
#include <vector>

namespace robotd::drivers {
namespace image_conversion_test {

RawImage Raw(const std::vector<uint8_t>& bytes, int width, int height, PixelLayout layout,
             size_t stride = 0) {
  return RawImage{bytes.data(), bytes.size(), width, height, stride, layout};
}

cv::Vec3b BgrAt(const cv::Mat& image, int x) { return image.at<cv::Vec3b>(0, x); }

TEST(ImageConversionTest, UyvyKnownValuesInVideoRange) {
  // Black (Y=16), white (Y=235), and BT.601 red (Y=81, U=90, V=240) as two pixel pairs each.
  const std::vector<uint8_t> uyvy = {128, 16, 128, 235, 90, 81, 240, 81};
  const cv::Mat bgr =
      ConvertToImage(Raw(uyvy, 4, 1, PixelLayout::kUyvy), OutputColor::kBgr, YuvRange::kVideo);
  ASSERT_EQ(bgr.type(), CV_8UC3);
  EXPECT_EQ(BgrAt(bgr, 0), cv::Vec3b(0, 0, 0));
  EXPECT_EQ(BgrAt(bgr, 1), cv::Vec3b(255, 255, 255));
  EXPECT_LE(BgrAt(bgr, 2)[0], 1);
  EXPECT_LE(BgrAt(bgr, 2)[1], 1);
  EXPECT_GE(BgrAt(bgr, 2)[2], 253);
  EXPECT_EQ(BgrAt(bgr, 3), BgrAt(bgr, 2));
}

TEST(ImageConversionTest, UyvyKnownValuesInFullRange) {
  // Mid gray and JFIF red (Y=76, U=85, V=255).
  const std::vector<uint8_t> uyvy = {128, 128, 128, 128, 85, 76, 255, 76};
  const cv::Mat bgr = ConvertToImage(Raw(uyvy, 4, 1, PixelLayout::kUyvy), OutputColor::kBgr, YuvRange::kFull);
  EXPECT_EQ(BgrAt(bgr, 0), cv::Vec3b(128, 128, 128));
  EXPECT_EQ(BgrAt(bgr, 1), cv::Vec3b(128, 128, 128));
  EXPECT_EQ(BgrAt(bgr, 2), cv::Vec3b(0, 0, 254));
}

TEST(ImageConversionTest, UyvyAndYuyvMatchOpenCvOnRandomImages) {
  cv::Mat packed(480, 640, CV_8UC2);
  cv::RNG rng(11);
  rng.fill(packed, cv::RNG::UNIFORM, 0, 256);
  const std::vector<uint8_t> bytes(packed.data, packed.data + packed.total() * packed.elemSize());
  const struct {
    PixelLayout layout;
    int bgr_code;
    int gray_code;
  } cases[] = {{PixelLayout::kUyvy, cv::COLOR_YUV2BGR_UYVY, cv::COLOR_YUV2GRAY_UYVY},
               {PixelLayout::kYuyv, cv::COLOR_YUV2BGR_YUYV, cv::COLOR_YUV2GRAY_YUYV}};
  for (const auto& c : cases) {
    SCOPED_TRACE(PixelLayoutName(c.layout));
    cv::Mat expected_bgr, expected_gray;
    cv::cvtColor(packed, expected_bgr, c.bgr_code);
    cv::cvtColor(packed, expected_gray, c.gray_code);
    const cv::Mat bgr = ConvertToImage(Raw(bytes, 640, 480, c.layout), OutputColor::kBgr, YuvRange::kVideo);
    const cv::Mat gray = ConvertToImage(Raw(bytes, 640, 480, c.layout), OutputColor::kGray, YuvRange::kVideo);
    EXPECT_EQ(cv::norm(bgr, expected_bgr, cv::NORM_INF), 0);
    EXPECT_EQ(cv::norm(gray, expected_gray, cv::NORM_INF), 0);
  }
}

TEST(ImageConversionTest, GrayIsTheLumaPlane) {
  const std::vector<uint8_t> uyvy = {10, 20, 30, 40, 50, 60, 70, 80};
  const cv::Mat gray =
      ConvertToImage(Raw(uyvy, 4, 1, PixelLayout::kUyvy), OutputColor::kGray, YuvRange::kFull);
  ASSERT_EQ(gray.type(), CV_8UC1);
  EXPECT_EQ(gray.at<uint8_t>(0, 0), 20);
  EXPECT_EQ(gray.at<uint8_t>(0, 1), 40);
  EXPECT_EQ(gray.at<uint8_t>(0, 2), 60);
  EXPECT_EQ(gray.at<uint8_t>(0, 3), 80);
  const std::vector<uint8_t> yuyv = {20, 10, 40, 30};
  const cv::Mat gray2 =
      ConvertToImage(Raw(yuyv, 2, 1, PixelLayout::kYuyv), OutputColor::kGray, YuvRange::kFull);
  EXPECT_EQ(gray2.at<uint8_t>(0, 0), 20);
  EXPECT_EQ(gray2.at<uint8_t>(0, 1), 40);
}

TEST(ImageConversionTest, Yuv411AndYuv444ShareTheChromaOfTheirGroup) {
  // One 4:1:1 group (U Y0 Y1 V Y2 Y3) of JFIF red luma/chroma, and the same as 4:4:4 pixels.
  const std::vector<uint8_t> yuv411 = {85, 76, 76, 255, 76, 76};
  const cv::Mat a =
      ConvertToImage(Raw(yuv411, 4, 1, PixelLayout::kYuv411Uyyvyy), OutputColor::kBgr, YuvRange::kFull);
  for (int x = 0; x < 4; ++x) EXPECT_EQ(BgrAt(a, x), cv::Vec3b(0, 0, 254)) << x;
  const std::vector<uint8_t> yuv444 = {85, 76, 255, 128, 200, 128};
  const cv::Mat b =
      ConvertToImage(Raw(yuv444, 2, 1, PixelLayout::kYuv444Uyv), OutputColor::kBgr, YuvRange::kFull);
  EXPECT_EQ(BgrAt(b, 0), cv::Vec3b(0, 0, 254));
  EXPECT_EQ(BgrAt(b, 1), cv::Vec3b(200, 200, 200));
}

TEST(ImageConversionTest, HonoursLineStride) {
  // Two lines of 2 pixels with 4 padding bytes after each line.
  const std::vector<uint8_t> padded = {128, 50, 128, 60, 9, 9, 9, 9, 128, 70, 128, 80, 9, 9, 9, 9};
  const cv::Mat gray =
      ConvertToImage(Raw(padded, 2, 2, PixelLayout::kUyvy, 8), OutputColor::kGray, YuvRange::kFull);
  EXPECT_EQ(gray.at<uint8_t>(1, 0), 70);
  EXPECT_EQ(gray.at<uint8_t>(1, 1), 80);
  // The last line needs no padding after it.
  const std::vector<uint8_t> trimmed(padded.begin(), padded.begin() + 12);
  EXPECT_NO_THROW(
      ConvertToImage(Raw(trimmed, 2, 2, PixelLayout::kUyvy, 8), OutputColor::kBgr, YuvRange::kFull));
}

TEST(ImageConversionTest, PackedRgbBgrAndGray) {
  const std::vector<uint8_t> rgb = {255, 0, 0, 0, 0, 255};
  const cv::Mat from_rgb =
      ConvertToImage(Raw(rgb, 2, 1, PixelLayout::kRgb24), OutputColor::kBgr, YuvRange::kFull);
  EXPECT_EQ(BgrAt(from_rgb, 0), cv::Vec3b(0, 0, 255));
  EXPECT_EQ(BgrAt(from_rgb, 1), cv::Vec3b(255, 0, 0));
  const cv::Mat from_bgr =
      ConvertToImage(Raw(rgb, 2, 1, PixelLayout::kBgr24), OutputColor::kBgr, YuvRange::kFull);
  EXPECT_EQ(BgrAt(from_bgr, 0), cv::Vec3b(255, 0, 0));
  const std::vector<uint8_t> gray = {7, 9};
  const cv::Mat expanded =
      ConvertToImage(Raw(gray, 2, 1, PixelLayout::kGray8), OutputColor::kBgr, YuvRange::kFull);
  EXPECT_EQ(BgrAt(expanded, 1), cv::Vec3b(9, 9, 9));
  const cv::Mat copy =
      ConvertToImage(Raw(gray, 2, 1, PixelLayout::kGray8), OutputColor::kGray, YuvRange::kFull);
  EXPECT_EQ(copy.at<uint8_t>(0, 0), 7);
  EXPECT_NE(copy.data, gray.data());  // a copy: the driver's buffer goes back to the ring
}

TEST(ImageConversionTest, RejectsInconsistentBuffers) {
  const std::vector<uint8_t> bytes(16, 128);
  // Odd width in a 4:2:2 layout.
  EXPECT_THROW(ConvertToImage(Raw(bytes, 3, 1, PixelLayout::kUyvy), OutputColor::kBgr, YuvRange::kVideo),
               ImageConversionError);
  // Buffer too short: 4x3 UYVY needs 24 bytes.
  EXPECT_THROW(ConvertToImage(Raw(bytes, 4, 3, PixelLayout::kUyvy), OutputColor::kBgr, YuvRange::kVideo),
               ImageConversionError);
  // Stride shorter than a line.
  EXPECT_THROW(ConvertToImage(Raw(bytes, 4, 1, PixelLayout::kUyvy, 4), OutputColor::kBgr, YuvRange::kVideo),
               ImageConversionError);
  EXPECT_THROW(ConvertToImage(Raw(bytes, 0, 1, PixelLayout::kUyvy), OutputColor::kBgr, YuvRange::kVideo),
               ImageConversionError);
  try {
    ConvertToImage(Raw(bytes, 4, 3, PixelLayout::kUyvy), OutputColor::kBgr, YuvRange::kVideo);
  } catch (const ImageConversionError& e) {
    EXPECT_NE(std::string(e.what()).find("UYVY 4x3"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("needs 24"), std::string::npos) << e.what();
  }
}

TEST(ImageConversionTest, LineBytesPerLayout) {
  EXPECT_EQ(PackedLineBytes(PixelLayout::kUyvy, 640), 1280u);
  EXPECT_EQ(PackedLineBytes(PixelLayout::kYuv411Uyyvyy, 640), 960u);
  EXPECT_EQ(PackedLineBytes(PixelLayout::kYuv444Uyv, 160), 480u);
  EXPECT_EQ(PackedLineBytes(PixelLayout::kGray8, 640), 640u);
  EXPECT_EQ(WidthMultiple(PixelLayout::kYuv411Uyyvyy), 4);
}

}  // namespace image_conversion_test
}  // namespace robotd::drivers
