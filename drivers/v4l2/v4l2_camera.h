#pragma once
// A USB (UVC) or other Video4Linux2 camera, streaming through mmap'ed driver buffers as the
// kernel's capture.c example does: the format is negotiated and read back (the driver may adjust
// it), the buffer count is whatever the driver grants, ioctls are retried on EINTR, an empty queue
// (EAGAIN) is waited out with select() and a timeout, the queue is drained to the newest frame,
// and a camera that fails or is unplugged is reported once and reopened once a second
// (drivers/reconnecting_device.h).
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "core/config_reader.h"
#include "drivers/camera.h"
#include "drivers/frame_sequence.h"
#include "drivers/image_conversion.h"
#include "drivers/reconnecting_device.h"
#include "drivers/v4l2/v4l2_syscalls.h"

struct v4l2_buffer;  // <linux/videodev2.h>

namespace robotd::drivers {

enum class V4l2PixelFormat { kYuyv, kUyvy, kGrey, kRgb24, kBgr24, kMjpeg };
uint32_t FourCc(V4l2PixelFormat format);              // V4L2_PIX_FMT_*
std::string PixelFormatName(V4l2PixelFormat format);  // config name: "yuyv", "mjpeg", ...
std::string FourCcText(uint32_t fourcc);              // "YUYV"

struct V4l2CameraOptions {
  std::string device = "/dev/video0";
  int width_px = 640;  // thesis setup: 640x480
  int height_px = 480;
  V4l2PixelFormat pixel_format = V4l2PixelFormat::kYuyv;  // what nearly every UVC camera offers
  double rate_hz = 30;      // requested with VIDIOC_S_PARM; 0 = the driver's choice
  int buffers = 4;          // requested; the driver may grant more or fewer
  bool exact_size = false;  // fail (rather than warn) when the driver adjusts the size
  OutputColor color = OutputColor::kBgr;
  YuvRange yuv_range = YuvRange::kVideo;  // V4L2's default YCbCr quantization is limited range
  bool use_libv4l2 = false;               // go through libv4l2 (user-space format conversion)
  Seconds stall_timeout{2.0};             // no frame for this long while streaming: the camera is lost
  Seconds reconnect_interval{1.0};        // reopen attempts at 1 Hz
  // Throws std::invalid_argument naming the field (core/options_check.h).
  void Check() const;
};

// Keys: device, width_px, height_px, pixel_format ("yuyv"|"uyvy"|"grey"|"rgb24"|"bgr24"|"mjpeg"),
// rate_hz, buffers, exact_size, color ("bgr"|"gray"), yuv_range ("video"|"full"), libv4l2,
// stall_timeout_s, reconnect_interval_s.
V4l2CameraOptions ReadV4l2CameraOptions(ConfigSection section);

class V4l2Camera final : public Camera {
 public:
  V4l2Camera(V4l2CameraOptions options, std::shared_ptr<V4l2Syscalls> syscalls, std::shared_ptr<Clock> clock);
  ~V4l2Camera() override;

  void Open() override;
  void Close() override;
  std::optional<Frame> Grab(Seconds timeout) override;
  // The negotiated size and rate once open (the requested ones before).
  CameraInfo Info() const override;
  DeviceHealth Health() const override;

  // What the driver granted at the last (re)open.
  int BufferCount() const;
  uint32_t BytesPerLine() const;
  uint64_t FramesDrained() const;

 private:
  struct Buffer {
    void* start = nullptr;
    size_t length = 0;
  };
  int Xioctl(unsigned long request, void* argument);  // retries EINTR
  [[noreturn]] void Throw(const std::string& what) const;
  void ConnectDevice();
  void Negotiate();
  void MapBuffers();
  void Disconnect();
  [[noreturn]] void Fail(const std::string& what);
  std::optional<Frame> GrabStreaming(Seconds timeout);
  std::optional<Frame> GrabDisconnected(Seconds timeout);
  // DQBUF: true with `buffer` filled, false on EAGAIN; throws errno text otherwise.
  bool Dequeue(v4l2_buffer* buffer);
  void Requeue(v4l2_buffer* buffer);
  Frame ToFrame(const v4l2_buffer& buffer, uint32_t drained, const cv::Mat& image);
  cv::Mat Decode(const v4l2_buffer& buffer) const;  // empty when undecodable

  const V4l2CameraOptions options_;
  const std::shared_ptr<V4l2Syscalls> sys_;
  const std::shared_ptr<Clock> clock_;
  const std::string name_;

  std::mutex device_mutex_;
  int fd_ = -1;
  bool streaming_ = false;
  std::vector<Buffer> buffers_;
  int width_px_ = 0, height_px_ = 0;
  uint32_t bytes_per_line_ = 0;
  double rate_hz_ = 0;
  Seconds last_frame_time_{0};
  uint32_t last_driver_sequence_ = 0;
  FrameSequence sequence_;

  // When to reopen, and the health `status` shows; its callbacks run under device_mutex_.
  ReconnectingDevice link_;

  mutable std::mutex status_mutex_;
  CameraInfo info_;
  int buffer_count_ = 0;
  uint32_t granted_bytes_per_line_ = 0;
};

}  // namespace robotd::drivers
