#pragma once
// Camera pixel layouts -> the images a Frame carries (CV_8UC3 BGR or CV_8UC1 gray).
// IIDC 640x480 YUV422 is UYVY; USB (UVC) cameras mostly deliver YUYV; IIDC also has
// 160x120 YUV444 (UYV) and 640x480 YUV411 (UYYVYY) modes.
#include <cstddef>
#include <cstdint>
#include <opencv2/core.hpp>
#include <stdexcept>
#include <string>

namespace robotd::drivers {

enum class PixelLayout {
  kUyvy,          // 4:2:2, bytes U0 Y0 V0 Y1 (IIDC YUV422)
  kYuyv,          // 4:2:2, bytes Y0 U0 Y1 V0 (V4L2 YUYV, most UVC cameras)
  kYuv411Uyyvyy,  // 4:1:1, bytes U Y0 Y1 V Y2 Y3 (IIDC YUV411)
  kYuv444Uyv,     // 4:4:4, bytes U Y V (IIDC YUV444)
  kRgb24,         // R G B
  kBgr24,         // B G R
  kGray8,         // Y only
};

// How Y, U and V are scaled. kVideo is ITU-R BT.601 "studio" range (Y 16..235), what OpenCV's
// COLOR_YUV2BGR_* and V4L2's default YCbCr quantization assume; kFull is Y 0..255 as libdc1394's
// own conversions (conversions.c, YUV2RGB) treat IIDC data.
enum class YuvRange { kVideo, kFull };

enum class OutputColor { kBgr, kGray };

// Raw bytes are bad for the stated size/layout (too short, odd width for 4:2:2, ...).
class ImageConversionError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

// A camera buffer as the driver hands it over; not owned.
struct RawImage {
  const uint8_t* data = nullptr;
  size_t size_bytes = 0;  // bytes valid at `data`
  int width_px = 0;
  int height_px = 0;
  size_t stride_bytes = 0;  // bytes per line (V4L2 bytesperline); 0 means tightly packed
  PixelLayout layout = PixelLayout::kUyvy;
};

// Bytes one line of `width_px` pixels needs in `layout` (without padding).
size_t PackedLineBytes(PixelLayout layout, int width_px);
// The pixel width a layout's packing requires to be a multiple of (2 for 4:2:2, 4 for 4:1:1).
int WidthMultiple(PixelLayout layout);
std::string PixelLayoutName(PixelLayout layout);

// Converts into a newly allocated image (the driver's buffer may be reused right after).
// Gray output from YUV is the Y plane as is (as OpenCV's COLOR_YUV2GRAY_* does).
// Throws ImageConversionError when the raw image is inconsistent.
cv::Mat ConvertToImage(const RawImage& raw, OutputColor color, YuvRange range);

}  // namespace robotd::drivers
