#pragma once
// IIDC (IEEE-1394 digital camera) vocabulary, mirrored from libdc1394 v2 so that the driver logic
// and its tests need no libdc1394 header. The numeric values equal libdc1394's enums
// (dc1394video_mode_t, dc1394framerate_t, dc1394feature_t, dc1394feature_mode_t); the real bus
// implementation checks that with static_asserts.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "drivers/device_health.h"
#include "drivers/image_conversion.h"

namespace robotd::drivers {

enum class IidcVideoMode : int {
  k160x120Yuv444 = 64,
  k320x240Yuv422,
  k640x480Yuv411,
  k640x480Yuv422,
  k640x480Rgb8,
  k640x480Mono8,
  k640x480Mono16,
  k800x600Yuv422,
  k800x600Rgb8,
  k800x600Mono8,
  k1024x768Yuv422,
  k1024x768Rgb8,
  k1024x768Mono8,
  k800x600Mono16,
  k1024x768Mono16,
  k1280x960Yuv422,
  k1280x960Rgb8,
  k1280x960Mono8,
  k1600x1200Yuv422,
  k1600x1200Rgb8,
  k1600x1200Mono8,
  k1280x960Mono16,
  k1600x1200Mono16,
  kExif,
  kFormat7_0,
  kFormat7_1,
  kFormat7_2,
  kFormat7_3,
  kFormat7_4,
  kFormat7_5,
  kFormat7_6,
  kFormat7_7,
};

enum class IidcFramerate : int { k1_875 = 32, k3_75, k7_5, k15, k30, k60, k120, k240 };

enum class IidcFeature : int {
  kBrightness = 416,
  kExposure,
  kSharpness,
  kWhiteBalance,
  kHue,
  kSaturation,
  kGamma,
  kShutter,
  kGain,
  kIris,
  kFocus,
  kTemperature,
  kTrigger,
  kTriggerDelay,
  kWhiteShading,
  kFrameRate,
  kZoom,
  kPan,
  kTilt,
  kOpticalFilter,
  kCaptureSize,
  kCaptureQuality,
};

enum class IidcFeatureMode : int { kManual = 736, kAuto, kOnePushAuto };

struct IidcModeDescription {
  IidcVideoMode mode;
  std::string name;  // config name, e.g. "640x480_yuv422"
  int width_px = 0;  // 0 for Format_7 / EXIF (size set elsewhere)
  int height_px = 0;
  std::optional<PixelLayout> layout;  // nullopt when the driver cannot convert it
};

// Every fixed IIDC mode (Formats 0-2), plus EXIF and Format_7 (listed, not convertible).
const std::vector<IidcModeDescription>& IidcModes();
const IidcModeDescription& Describe(IidcVideoMode mode);
std::optional<IidcVideoMode> IidcModeByName(const std::string& name);
std::vector<std::string> IidcModeNames();

double FramerateHz(IidcFramerate rate);
std::optional<IidcFramerate> FramerateFromHz(double hz);  // exact IIDC rates only
std::vector<IidcFramerate> AllFramerates();
std::string FramerateName(IidcFramerate rate);  // "30", "7.5", "1.875"

std::string FeatureName(IidcFeature feature);  // config name, e.g. "white_balance"
std::optional<IidcFeature> FeatureByName(const std::string& name);
std::vector<IidcFeature> AllFeatures();
std::string FeatureModeName(IidcFeatureMode mode);  // "manual", "auto", "one_push"

// The camera's description of one feature (dc1394feature_info_t, the fields we use).
struct IidcFeatureInfo {
  IidcFeature id = IidcFeature::kBrightness;
  bool available = false;
  bool on_off_capable = false;
  bool is_on = false;
  std::vector<IidcFeatureMode> modes;  // control modes the camera offers for it
  IidcFeatureMode current_mode = IidcFeatureMode::kManual;
  uint32_t min = 0, max = 0, value = 0;
  uint32_t bu_value = 0, rv_value = 0;  // white balance only
  bool absolute_capable = false;
  bool absolute_control = false;
  double absolute_min = 0, absolute_max = 0, absolute_value = 0;
};

struct IidcCameraId {
  uint64_t guid = 0;
  int unit = 0;
};
std::string GuidText(uint64_t guid);  // 16 hex digits, as camera1394 prints it

// A frame lent by the DMA ring; valid until given back with Enqueue.
struct IidcRawFrame {
  const uint8_t* image = nullptr;
  size_t image_bytes = 0;
  int width_px = 0;
  int height_px = 0;
  size_t stride_bytes = 0;
  uint64_t timestamp_us = 0;   // Unix time at which the frame landed in the ring
  uint32_t frames_behind = 0;  // frames still waiting in the ring after this one
  bool corrupt = false;        // dc1394_capture_is_frame_corrupt
  void* handle = nullptr;      // the seam's own reference (dc1394video_frame_t*)
};

// A libdc1394 call failed; carries the call, libdc1394's error text and code.
class IidcError : public DriverError {
 public:
  IidcError(const std::string& call, int code, const std::string& text)
      : DriverError("iidc", call + ": " + text), call_(call), code_(code) {}
  const std::string& call() const { return call_; }
  int code() const { return code_; }

 private:
  std::string call_;
  int code_;
};

}  // namespace robotd::drivers
