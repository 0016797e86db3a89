// The real IIDC seam: each method forwards to one libdc1394 v2 call and turns its error code into
// an IidcError. Sequence and API facts: libdc1394's grab_color_image.c example, capture.h, iso.h,
// video.h.
#include <dc1394/dc1394.h>
#include <poll.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstring>

#include "core/logging.h"
#include "drivers/iidc/iidc_bus.h"

namespace robotd::drivers {
namespace {

static_assert(static_cast<int>(IidcVideoMode::k160x120Yuv444) == DC1394_VIDEO_MODE_160x120_YUV444);
static_assert(static_cast<int>(IidcVideoMode::k640x480Yuv422) == DC1394_VIDEO_MODE_640x480_YUV422);
static_assert(static_cast<int>(IidcVideoMode::k1600x1200Mono16) == DC1394_VIDEO_MODE_1600x1200_MONO16);
static_assert(static_cast<int>(IidcVideoMode::kFormat7_7) == DC1394_VIDEO_MODE_FORMAT7_7);
static_assert(static_cast<int>(IidcFramerate::k1_875) == DC1394_FRAMERATE_1_875);
static_assert(static_cast<int>(IidcFramerate::k240) == DC1394_FRAMERATE_240);
static_assert(static_cast<int>(IidcFeature::kBrightness) == DC1394_FEATURE_BRIGHTNESS);
static_assert(static_cast<int>(IidcFeature::kZoom) == DC1394_FEATURE_ZOOM);
static_assert(static_cast<int>(IidcFeature::kCaptureQuality) == DC1394_FEATURE_CAPTURE_QUALITY);
static_assert(static_cast<int>(IidcFeatureMode::kManual) == DC1394_FEATURE_MODE_MANUAL);
static_assert(static_cast<int>(IidcFeatureMode::kOnePushAuto) == DC1394_FEATURE_MODE_ONE_PUSH_AUTO);

void Check(dc1394error_t error, const char* call) {
  if (error != DC1394_SUCCESS) throw IidcError(call, static_cast<int>(error), dc1394_error_get_string(error));
}

// Calls a libdc1394 function and throws IidcError naming it when it fails: the name in the error
// is the function's own, never a string that can drift from the call.
#define ROBOTD_DC1394(function, ...) Check(function(__VA_ARGS__), #function)

dc1394feature_t Native(IidcFeature feature) { return static_cast<dc1394feature_t>(feature); }

dc1394switch_t Switch(bool on) { return on ? DC1394_ON : DC1394_OFF; }

dc1394speed_t IsoSpeed(int mbps) {
  switch (mbps) {
    case 100:
      return DC1394_ISO_SPEED_100;
    case 200:
      return DC1394_ISO_SPEED_200;
    case 400:
      return DC1394_ISO_SPEED_400;
    case 800:
      return DC1394_ISO_SPEED_800;
    case 1600:
      return DC1394_ISO_SPEED_1600;
    case 3200:
      return DC1394_ISO_SPEED_3200;
    default:
      break;
  }
  throw IidcError("dc1394_video_set_iso_speed", DC1394_INVALID_ISO_SPEED,
                  "no IIDC speed of " + std::to_string(mbps) + " Mbit/s");
}

// libdc1394 logs to stderr by itself; route it into our "iidc" logger instead.
void LogHandler(dc1394log_t type, const char* message, void*) {
  auto log = Logger("iidc");
  if (type == DC1394_LOG_ERROR) {
    log->error("libdc1394: {}", message);
  } else if (type == DC1394_LOG_WARNING) {
    log->warn("libdc1394: {}", message);
  } else {
    log->debug("libdc1394: {}", message);
  }
}

class Libdc1394Device final : public IidcDevice {
 public:
  Libdc1394Device(dc1394camera_t* camera, IidcCameraId id) : camera_(camera), id_(id) {}
  ~Libdc1394Device() override { dc1394_camera_free(camera_); }

  IidcCameraId Id() const override { return id_; }
  std::string Vendor() const override { return camera_->vendor ? camera_->vendor : ""; }
  std::string Model() const override { return camera_->model ? camera_->model : ""; }
  bool BModeCapable() const override { return camera_->bmode_capable == DC1394_TRUE; }

  std::vector<IidcVideoMode> SupportedModes() override {
    dc1394video_modes_t modes;
    ROBOTD_DC1394(dc1394_video_get_supported_modes, camera_, &modes);
    std::vector<IidcVideoMode> result;
    for (uint32_t i = 0; i < modes.num; ++i) result.push_back(static_cast<IidcVideoMode>(modes.modes[i]));
    return result;
  }

  std::vector<IidcFramerate> SupportedFramerates(IidcVideoMode mode) override {
    dc1394framerates_t rates;
    ROBOTD_DC1394(dc1394_video_get_supported_framerates, camera_, static_cast<dc1394video_mode_t>(mode),
                  &rates);
    std::vector<IidcFramerate> result;
    for (uint32_t i = 0; i < rates.num; ++i)
      result.push_back(static_cast<IidcFramerate>(rates.framerates[i]));
    return result;
  }

  std::vector<IidcFeatureInfo> Features() override {
    dc1394featureset_t set;
    ROBOTD_DC1394(dc1394_feature_get_all, camera_, &set);
    std::vector<IidcFeatureInfo> result;
    for (const dc1394feature_info_t& f : set.feature) {
      IidcFeatureInfo info;
      info.id = static_cast<IidcFeature>(f.id);
      info.available = f.available == DC1394_TRUE;
      info.on_off_capable = f.on_off_capable == DC1394_TRUE;
      info.is_on = f.is_on == DC1394_ON;
      for (uint32_t m = 0; m < f.modes.num; ++m)
        info.modes.push_back(static_cast<IidcFeatureMode>(f.modes.modes[m]));
      info.current_mode = static_cast<IidcFeatureMode>(f.current_mode);
      info.min = f.min;
      info.max = f.max;
      info.value = f.value;
      info.bu_value = f.BU_value;
      info.rv_value = f.RV_value;
      info.absolute_capable = f.absolute_capable == DC1394_TRUE;
      info.absolute_control = f.abs_control == DC1394_ON;
      info.absolute_min = f.abs_min;
      info.absolute_max = f.abs_max;
      info.absolute_value = f.abs_value;
      result.push_back(std::move(info));
    }
    return result;
  }

  void ResetCamera() override { ROBOTD_DC1394(dc1394_camera_reset, camera_); }
  void SetOperationMode1394b(bool b_mode) override {
    ROBOTD_DC1394(dc1394_video_set_operation_mode, camera_,
                  b_mode ? DC1394_OPERATION_MODE_1394B : DC1394_OPERATION_MODE_LEGACY);
  }
  void SetIsoSpeed(int mbps) override { ROBOTD_DC1394(dc1394_video_set_iso_speed, camera_, IsoSpeed(mbps)); }
  void SetVideoMode(IidcVideoMode mode) override {
    ROBOTD_DC1394(dc1394_video_set_mode, camera_, static_cast<dc1394video_mode_t>(mode));
  }
  void SetFramerate(IidcFramerate rate) override {
    ROBOTD_DC1394(dc1394_video_set_framerate, camera_, static_cast<dc1394framerate_t>(rate));
  }
  void SetFeaturePower(IidcFeature feature, bool on) override {
    ROBOTD_DC1394(dc1394_feature_set_power, camera_, Native(feature), Switch(on));
  }
  void SetFeatureMode(IidcFeature feature, IidcFeatureMode mode) override {
    ROBOTD_DC1394(dc1394_feature_set_mode, camera_, Native(feature), static_cast<dc1394feature_mode_t>(mode));
  }
  void SetFeatureValue(IidcFeature feature, uint32_t value) override {
    ROBOTD_DC1394(dc1394_feature_set_value, camera_, Native(feature), value);
  }
  void SetWhiteBalance(uint32_t bu, uint32_t rv) override {
    ROBOTD_DC1394(dc1394_feature_whitebalance_set_value, camera_, bu, rv);
  }
  void SetAbsoluteControl(IidcFeature feature, bool on) override {
    ROBOTD_DC1394(dc1394_feature_set_absolute_control, camera_, Native(feature), Switch(on));
  }
  void SetAbsoluteValue(IidcFeature feature, double value) override {
    ROBOTD_DC1394(dc1394_feature_set_absolute_value, camera_, Native(feature), static_cast<float>(value));
  }

  void CaptureSetup(int dma_buffers) override {
    ROBOTD_DC1394(dc1394_capture_setup, camera_, static_cast<uint32_t>(dma_buffers),
                  DC1394_CAPTURE_FLAGS_DEFAULT);
  }
  void CaptureStop() override { ROBOTD_DC1394(dc1394_capture_stop, camera_); }
  void SetTransmission(bool on) override {
    ROBOTD_DC1394(dc1394_video_set_transmission, camera_, Switch(on));
  }
  uint32_t IsoChannel() override {
    uint32_t channel = 0;
    ROBOTD_DC1394(dc1394_video_get_iso_channel, camera_, &channel);
    return channel;
  }
  uint32_t BandwidthUsage() override {
    uint32_t units = 0;
    ROBOTD_DC1394(dc1394_video_get_bandwidth_usage, camera_, &units);
    return units;
  }
  void ReleaseAllIso() override { ROBOTD_DC1394(dc1394_iso_release_all, camera_); }
  void ReleaseIsoChannel(uint32_t channel) override {
    ROBOTD_DC1394(dc1394_iso_release_channel, camera_, static_cast<int>(channel));
  }
  void ReleaseIsoBandwidth(uint32_t units) override {
    ROBOTD_DC1394(dc1394_iso_release_bandwidth, camera_, static_cast<int>(units));
  }
  void ResetBus() override { ROBOTD_DC1394(dc1394_reset_bus, camera_); }

  bool WaitForFrame(Seconds timeout) override {
    pollfd descriptor{};
    descriptor.fd = dc1394_capture_get_fileno(camera_);
    if (descriptor.fd < 0)
      throw IidcError("dc1394_capture_get_fileno", DC1394_CAPTURE_IS_NOT_SET, "no capture descriptor");
    descriptor.events = POLLIN;
    const int timeout_ms = std::max(0, static_cast<int>(std::ceil(timeout.count() * 1000)));
    const int ready = poll(&descriptor, 1, timeout_ms);
    if (ready < 0) {
      if (errno == EINTR) return false;  // the caller loops until its deadline
      throw IidcError("poll", DC1394_FAILURE, std::strerror(errno));
    }
    if (ready > 0 && (descriptor.revents & (POLLERR | POLLHUP | POLLNVAL)) != 0) {
      throw IidcError("poll", DC1394_FAILURE, "capture descriptor reports an error or hang-up");
    }
    return ready > 0;
  }

  std::optional<IidcRawFrame> DequeuePoll() override {
    dc1394video_frame_t* frame = nullptr;
    ROBOTD_DC1394(dc1394_capture_dequeue, camera_, DC1394_CAPTURE_POLICY_POLL, &frame);
    if (frame == nullptr) return std::nullopt;
    IidcRawFrame raw;
    raw.image = frame->image;
    raw.image_bytes = frame->image_bytes;
    raw.width_px = static_cast<int>(frame->size[0]);
    raw.height_px = static_cast<int>(frame->size[1]);
    raw.stride_bytes = frame->stride;
    raw.timestamp_us = frame->timestamp;
    raw.frames_behind = frame->frames_behind;
    raw.corrupt = dc1394_capture_is_frame_corrupt(camera_, frame) == DC1394_TRUE;
    raw.handle = frame;
    return raw;
  }

  void Enqueue(const IidcRawFrame& frame) override {
    ROBOTD_DC1394(dc1394_capture_enqueue, camera_, static_cast<dc1394video_frame_t*>(frame.handle));
  }

  uint64_t UnixTimeMicros() const override {
    return static_cast<uint64_t>(std::chrono::duration_cast<std::chrono::microseconds>(
                                     std::chrono::system_clock::now().time_since_epoch())
                                     .count());
  }

 private:
  dc1394camera_t* camera_;
  IidcCameraId id_;
};

class Libdc1394Bus final : public IidcBus {
 public:
  Libdc1394Bus() {
    for (dc1394log_t type : {DC1394_LOG_ERROR, DC1394_LOG_WARNING, DC1394_LOG_DEBUG}) {
      dc1394_log_register_handler(type, LogHandler, nullptr);
    }
    context_ = dc1394_new();
    if (context_ == nullptr) {
      throw DriverError(
          "iidc", "dc1394_new failed: no IEEE-1394 stack, or no permission on /dev/fw* (or /dev/raw1394)");
    }
  }
  ~Libdc1394Bus() override { dc1394_free(context_); }

  std::vector<IidcCameraId> Enumerate() override {
    dc1394camera_list_t* list = nullptr;
    ROBOTD_DC1394(dc1394_camera_enumerate, context_, &list);
    std::vector<IidcCameraId> ids;
    for (uint32_t i = 0; i < list->num; ++i)
      ids.push_back(IidcCameraId{list->ids[i].guid, list->ids[i].unit});
    dc1394_camera_free_list(list);
    return ids;
  }

  std::unique_ptr<IidcDevice> Open(const IidcCameraId& id) override {
    dc1394camera_t* camera = dc1394_camera_new_unit(context_, id.guid, id.unit);
    if (camera == nullptr) {
      throw IidcError("dc1394_camera_new_unit", DC1394_CAMERA_NOT_INITIALIZED,
                      "cannot open camera " + GuidText(id.guid));
    }
    return std::make_unique<Libdc1394Device>(camera, id);
  }

 private:
  dc1394_t* context_ = nullptr;
};

}  // namespace

std::unique_ptr<IidcBus> MakeLibdc1394Bus() { return std::make_unique<Libdc1394Bus>(); }

#undef ROBOTD_DC1394  // a unity build puts other files after this one

}  // namespace robotd::drivers
