#pragma once
// The IIDC (IEEE-1394) camera driver, made for the Sony DFW-VL500 of the thesis setup: 640x480
// YUV422 (UYVY) at 30 frames/s over S400. Everything the camera offers is enumerated and checked
// at Open (a mode, rate or feature it lacks is an error that lists what it has). Frames come from
// libdc1394's DMA ring by polling with a timeout (never a blocking wait, which hangs forever when
// the camera stops), the ring is drained to the newest frame, and the frame's timestamp is the
// driver's. When the camera fails or disappears, Grab reports it once and then tries to reopen it
// once a second (as ros camera1394 does; the policy is drivers/reconnecting_device.h).
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "core/config_reader.h"
#include "drivers/camera.h"
#include "drivers/frame_sequence.h"
#include "drivers/iidc/iidc_bus.h"
#include "drivers/iidc/iidc_features.h"
#include "drivers/reconnecting_device.h"

namespace robotd::drivers {

struct IidcCameraOptions {
  std::optional<uint64_t> guid;  // the camera to use; nullopt = the first one found
  IidcVideoMode video_mode = IidcVideoMode::k640x480Yuv422;  // DFW-VL500: 640x480 YUV422 (UYVY)
  IidcFramerate framerate = IidcFramerate::k30;              // DFW-VL500 at its full 30 frames/s
  int iso_speed_mbps = 400;                  // S400; above 400 needs 1394b, which a DFW-VL500 (1394a) lacks
  int dma_buffers = 4;                       // DMA ring size (libdc1394's example uses 4)
  OutputColor color = OutputColor::kBgr;     // what Frame::image holds
  YuvRange yuv_range = YuvRange::kFull;      // IIDC YUV is full range, as libdc1394's conversions take it
  bool reset_camera_on_open = false;         // dc1394_camera_reset at open (camera1394: off by default)
  bool allow_bus_reset = true;               // last resort when ISO resources cannot be had
  Seconds bus_reset_settle{1.0};             // wait after a bus reset (ICL's DCDevice waits 1 s)
  Seconds stall_timeout{2.0};                // no frame for this long while streaming: the camera is lost
  Seconds reconnect_interval{1.0};           // reopen attempts at 1 Hz (camera1394)
  Seconds timestamp_offset{0};               // added to the driver's timestamps (camera1394 time_offset)
  std::vector<IidcFeatureSetting> features;  // applied in order at every (re)open
  // Throws std::invalid_argument naming the field (core/options_check.h).
  void Check() const;
};

// Keys: guid (hex string), video_mode, rate_hz, iso_speed, dma_buffers, color ("bgr"|"gray"),
// yuv_range ("full"|"video"), reset_camera_on_open, allow_bus_reset, stall_timeout_s,
// reconnect_interval_s, timestamp_offset_s, and [features.<name>] tables with control
// ("manual"|"auto"|"one_push"|"off"), value, absolute, bu, rv.
IidcCameraOptions ReadIidcCameraOptions(ConfigSection section);

class IidcCamera final : public Camera {
 public:
  using BusFactory = std::function<std::unique_ptr<IidcBus>()>;
  IidcCamera(IidcCameraOptions options, BusFactory bus_factory, std::shared_ptr<Clock> clock);
  ~IidcCamera() override;

  void Open() override;
  void Close() override;
  std::optional<Frame> Grab(Seconds timeout) override;
  CameraInfo Info() const override;
  DeviceHealth Health() const override;

  // Changes one feature while streaming (checked against what the camera offers, like the
  // configured ones) and keeps it for later reconnects. Throws DriverError.
  void SetFeature(const IidcFeatureSetting& setting);
  // The features the camera offered at the last (re)open, with their values then.
  std::vector<IidcFeatureInfo> Features() const;
  // Frames skipped to deliver the newest one, since start-up.
  uint64_t FramesDrained() const;

 private:
  void ConnectDevice();  // enumerate, open, validate, configure, start streaming
  void DisconnectDevice();
  void Configure();
  void StartCapture();
  void ApplyFeature(const IidcFeatureSetting& setting);
  void Disconnect();
  [[noreturn]] void Fail(const std::string& what);
  std::optional<Frame> GrabStreaming(Seconds timeout);
  std::optional<Frame> GrabDisconnected(Seconds timeout);
  Frame ToFrame(const IidcRawFrame& raw, uint32_t drained);

  const IidcCameraOptions options_;
  const BusFactory bus_factory_;
  const std::shared_ptr<Clock> clock_;

  // Device state, owned by whoever calls Open/Grab/Close (serialised by device_mutex_).
  std::mutex device_mutex_;
  std::unique_ptr<IidcBus> bus_;
  std::unique_ptr<IidcDevice> device_;
  Seconds last_frame_time_{0};  // clock time of the last frame (or of the connect)
  uint64_t last_timestamp_us_ = 0;
  FrameSequence sequence_;
  std::vector<IidcFeatureSetting> features_;  // configured + changed at run time

  // When to reopen, and the health `status` shows; its callbacks run under device_mutex_.
  ReconnectingDevice link_;

  // What others may read at any time.
  mutable std::mutex status_mutex_;
  CameraInfo info_;
  std::vector<IidcFeatureInfo> feature_info_;
};

}  // namespace robotd::drivers
