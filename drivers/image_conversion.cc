#include "drivers/image_conversion.h"

#include <algorithm>
#include <opencv2/imgproc.hpp>

#include "core/enum_names.h"

namespace robotd::drivers {
namespace {

constexpr int kShift = 20;
constexpr int kHalf = 1 << (kShift - 1);

// Fixed-point YUV -> BGR coefficients (2^20 scale). kVideo uses OpenCV's ITU-R BT.601 constants
// (color_yuv: ITUR_BT_601_CY ... CVR) so results match cv::cvtColor exactly; kFull uses the JFIF
// full-range matrix (1.402, -0.344136, -0.714136, 1.772).
struct YuvCoefficients {
  int y_scale;
  int y_offset;
  int v_to_r;
  int u_to_g;
  int v_to_g;
  int u_to_b;
};
constexpr YuvCoefficients kVideoCoefficients{1220542, 16, 1673527, -409993, -852492, 2116026};
constexpr YuvCoefficients kFullCoefficients{1 << kShift, 0, 1470104, -360857, -748830, 1858077};

inline uint8_t Saturate(int value) { return static_cast<uint8_t>(std::clamp(value, 0, 255)); }

// Writes one BGR pixel; `ruv`, `guv`, `buv` are the chroma terms shared by the pixels of a group.
inline void PutBgr(uint8_t* out, int y, int ruv, int guv, int buv, const YuvCoefficients& c) {
  const int scaled_y = std::max(0, y - c.y_offset) * c.y_scale;
  out[0] = Saturate((scaled_y + buv) >> kShift);
  out[1] = Saturate((scaled_y + guv) >> kShift);
  out[2] = Saturate((scaled_y + ruv) >> kShift);
}

struct Chroma {
  int ruv, guv, buv;
};
inline Chroma ChromaTerms(int u, int v, const YuvCoefficients& c) {
  const int du = u - 128;
  const int dv = v - 128;
  return Chroma{kHalf + c.v_to_r * dv, kHalf + c.v_to_g * dv + c.u_to_g * du, kHalf + c.u_to_b * du};
}

// Byte offsets of the samples in one group of a YUV layout.
struct YuvGroup {
  int bytes;   // bytes per group
  int pixels;  // pixels per group
  int u, v;    // offsets of U and V
  int y[4];    // offsets of the Y samples, `pixels` of them
};
YuvGroup GroupOf(PixelLayout layout) {
  switch (layout) {
    case PixelLayout::kUyvy:
      return YuvGroup{4, 2, 0, 2, {1, 3, 0, 0}};
    case PixelLayout::kYuyv:
      return YuvGroup{4, 2, 1, 3, {0, 2, 0, 0}};
    case PixelLayout::kYuv411Uyyvyy:
      return YuvGroup{6, 4, 0, 3, {1, 2, 4, 5}};
    case PixelLayout::kYuv444Uyv:
      return YuvGroup{3, 1, 0, 2, {1, 0, 0, 0}};
    default:
      break;
  }
  throw ImageConversionError("not a YUV layout: " + PixelLayoutName(layout));
}

bool IsYuv(PixelLayout layout) {
  return layout == PixelLayout::kUyvy || layout == PixelLayout::kYuyv ||
         layout == PixelLayout::kYuv411Uyyvyy || layout == PixelLayout::kYuv444Uyv;
}

void YuvLineToBgr(const uint8_t* in, uint8_t* out, int width_px, const YuvGroup& g,
                  const YuvCoefficients& c) {
  for (int x = 0; x < width_px; x += g.pixels, in += g.bytes) {
    const Chroma chroma = ChromaTerms(in[g.u], in[g.v], c);
    for (int k = 0; k < g.pixels; ++k, out += 3)
      PutBgr(out, in[g.y[k]], chroma.ruv, chroma.guv, chroma.buv, c);
  }
}

void YuvLineToGray(const uint8_t* in, uint8_t* out, int width_px, const YuvGroup& g) {
  for (int x = 0; x < width_px; x += g.pixels, in += g.bytes) {
    for (int k = 0; k < g.pixels; ++k) *out++ = in[g.y[k]];
  }
}

}  // namespace

size_t PackedLineBytes(PixelLayout layout, int width_px) {
  const auto w = static_cast<size_t>(std::max(width_px, 0));
  switch (layout) {
    case PixelLayout::kUyvy:
    case PixelLayout::kYuyv:
      return w * 2;
    case PixelLayout::kYuv411Uyyvyy:
      return w * 3 / 2;
    case PixelLayout::kYuv444Uyv:
    case PixelLayout::kRgb24:
    case PixelLayout::kBgr24:
      return w * 3;
    case PixelLayout::kGray8:
      return w;
  }
  return 0;
}

int WidthMultiple(PixelLayout layout) {
  switch (layout) {
    case PixelLayout::kUyvy:
    case PixelLayout::kYuyv:
      return 2;
    case PixelLayout::kYuv411Uyyvyy:
      return 4;
    default:
      return 1;
  }
}

std::string PixelLayoutName(PixelLayout layout) {
  static constexpr EnumName<PixelLayout> kNames[] = {{PixelLayout::kUyvy, "UYVY"},
                                                     {PixelLayout::kYuyv, "YUYV"},
                                                     {PixelLayout::kYuv411Uyyvyy, "YUV411 (UYYVYY)"},
                                                     {PixelLayout::kYuv444Uyv, "YUV444 (UYV)"},
                                                     {PixelLayout::kRgb24, "RGB24"},
                                                     {PixelLayout::kBgr24, "BGR24"},
                                                     {PixelLayout::kGray8, "GRAY8"}};
  return NameIn(kNames, layout);
}

cv::Mat ConvertToImage(const RawImage& raw, OutputColor color, YuvRange range) {
  const std::string what =
      PixelLayoutName(raw.layout) + " " + std::to_string(raw.width_px) + "x" + std::to_string(raw.height_px);
  if (raw.width_px <= 0 || raw.height_px <= 0) throw ImageConversionError(what + ": empty image size");
  if (raw.data == nullptr) throw ImageConversionError(what + ": no data");
  if (raw.width_px % WidthMultiple(raw.layout) != 0) {
    throw ImageConversionError(what + ": width must be a multiple of " +
                               std::to_string(WidthMultiple(raw.layout)));
  }
  const size_t line_bytes = PackedLineBytes(raw.layout, raw.width_px);
  const size_t stride = raw.stride_bytes == 0 ? line_bytes : raw.stride_bytes;
  if (stride < line_bytes) {
    throw ImageConversionError(what + ": stride " + std::to_string(stride) +
                               " bytes is shorter than a line (" + std::to_string(line_bytes) + " bytes)");
  }
  const size_t needed = stride * static_cast<size_t>(raw.height_px - 1) + line_bytes;
  if (raw.size_bytes < needed) {
    throw ImageConversionError(what + ": buffer holds " + std::to_string(raw.size_bytes) + " bytes, needs " +
                               std::to_string(needed));
  }

  const int out_type = color == OutputColor::kBgr ? CV_8UC3 : CV_8UC1;
  cv::Mat out(raw.height_px, raw.width_px, out_type);
  if (IsYuv(raw.layout)) {
    const YuvGroup group = GroupOf(raw.layout);
    const YuvCoefficients& c = range == YuvRange::kVideo ? kVideoCoefficients : kFullCoefficients;
    for (int row = 0; row < raw.height_px; ++row) {
      const uint8_t* in = raw.data + stride * static_cast<size_t>(row);
      if (color == OutputColor::kBgr) {
        YuvLineToBgr(in, out.ptr<uint8_t>(row), raw.width_px, group, c);
      } else {
        YuvLineToGray(in, out.ptr<uint8_t>(row), raw.width_px, group);
      }
    }
    return out;
  }
  // Packed RGB/BGR/gray: a header over the caller's bytes (const only by convention: OpenCV reads).
  const int in_type = raw.layout == PixelLayout::kGray8 ? CV_8UC1 : CV_8UC3;
  const cv::Mat in(raw.height_px, raw.width_px, in_type, const_cast<uint8_t*>(raw.data), stride);
  int code = -1;
  if (raw.layout == PixelLayout::kGray8) code = color == OutputColor::kBgr ? cv::COLOR_GRAY2BGR : -1;
  if (raw.layout == PixelLayout::kRgb24)
    code = color == OutputColor::kBgr ? cv::COLOR_RGB2BGR : cv::COLOR_RGB2GRAY;
  if (raw.layout == PixelLayout::kBgr24) code = color == OutputColor::kBgr ? -1 : cv::COLOR_BGR2GRAY;
  if (code < 0) {
    in.copyTo(out);
  } else {
    cv::cvtColor(in, out, code);
  }
  return out;
}

}  // namespace robotd::drivers
