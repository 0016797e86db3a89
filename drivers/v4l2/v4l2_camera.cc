#include "drivers/v4l2/v4l2_camera.h"

#include <fcntl.h>
#include <linux/videodev2.h>
#include <sys/mman.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/enum_names.h"
#include "core/locked_copy.h"
#include "core/logging.h"
#include "core/options_check.h"

namespace robotd::drivers {
namespace {

// Everything the driver knows about a pixel format, in one place.
struct PixelFormatFacts {
  V4l2PixelFormat format;
  uint32_t fourcc;                    // V4L2_PIX_FMT_*
  const char* name;                   // the config name
  std::optional<PixelLayout> layout;  // nullopt: compressed, decoded with OpenCV
};
const PixelFormatFacts kPixelFormats[] = {
    {V4l2PixelFormat::kYuyv, V4L2_PIX_FMT_YUYV, "yuyv", PixelLayout::kYuyv},
    {V4l2PixelFormat::kUyvy, V4L2_PIX_FMT_UYVY, "uyvy", PixelLayout::kUyvy},
    {V4l2PixelFormat::kGrey, V4L2_PIX_FMT_GREY, "grey", PixelLayout::kGray8},
    {V4l2PixelFormat::kRgb24, V4L2_PIX_FMT_RGB24, "rgb24", PixelLayout::kRgb24},
    {V4l2PixelFormat::kBgr24, V4L2_PIX_FMT_BGR24, "bgr24", PixelLayout::kBgr24},
    {V4l2PixelFormat::kMjpeg, V4L2_PIX_FMT_MJPEG, "mjpeg", std::nullopt},
};

const PixelFormatFacts* FactsOf(V4l2PixelFormat format) {
  for (const PixelFormatFacts& facts : kPixelFormats) {
    if (facts.format == format) return &facts;
  }
  return nullptr;
}

std::optional<PixelLayout> LayoutOf(V4l2PixelFormat format) {
  const PixelFormatFacts* facts = FactsOf(format);
  return facts != nullptr ? facts->layout : std::nullopt;
}

std::string ErrnoText(int error) { return std::strerror(error); }

}  // namespace

uint32_t FourCc(V4l2PixelFormat format) {
  const PixelFormatFacts* facts = FactsOf(format);
  return facts != nullptr ? facts->fourcc : 0;
}

std::string PixelFormatName(V4l2PixelFormat format) {
  const PixelFormatFacts* facts = FactsOf(format);
  return facts != nullptr ? facts->name : "unknown";
}

std::string FourCcText(uint32_t fourcc) {
  std::string text;
  for (int shift = 0; shift < 32; shift += 8) {
    const char c = static_cast<char>((fourcc >> shift) & 0xFF);
    text += (c >= 32 && c < 127) ? c : '?';
  }
  while (!text.empty() && text.back() == ' ') text.pop_back();
  return text;
}

void V4l2CameraOptions::Check() const {
  const OptionsCheck check("V4l2CameraOptions");
  check.NotEmpty("device", device)
      .InRange("width_px", width_px, 16, 8192)
      .InRange("height_px", height_px, 16, 8192)
      .That(width_px % 2 == 0 ||
                (pixel_format != V4l2PixelFormat::kYuyv && pixel_format != V4l2PixelFormat::kUyvy),
            "width_px", "4:2:2 formats need an even width, got " + std::to_string(width_px))
      .InRange("rate_hz", rate_hz, 0, 1000)
      .InRange("buffers", buffers, 2, 32)
      .InRange("stall_timeout", stall_timeout.count(), 0.1, 60)
      .InRange("reconnect_interval", reconnect_interval.count(), 0.1, 60);
}

V4l2CameraOptions ReadV4l2CameraOptions(ConfigSection section) {
  V4l2CameraOptions options;
  options.device = section.String("device", options.device);
  if (options.device.empty()) section.Fail("device", "must name a device, e.g. \"/dev/video0\"");
  options.width_px = static_cast<int>(section.Integer("width_px", options.width_px, 16, 8192));
  options.height_px = static_cast<int>(section.Integer("height_px", options.height_px, 16, 8192));
  std::vector<std::string> names;
  for (const PixelFormatFacts& facts : kPixelFormats) names.push_back(facts.name);
  const std::string format = section.Choice("pixel_format", PixelFormatName(options.pixel_format), names);
  for (const PixelFormatFacts& facts : kPixelFormats) {
    if (facts.name == format) options.pixel_format = facts.format;
  }
  if (options.width_px % 2 != 0 &&
      (options.pixel_format == V4l2PixelFormat::kYuyv || options.pixel_format == V4l2PixelFormat::kUyvy)) {
    section.Fail("width_px", "4:2:2 formats need an even width");
  }
  options.rate_hz = section.Number("rate_hz", options.rate_hz, 0, 1000);
  options.buffers = static_cast<int>(section.Integer("buffers", options.buffers, 2, 32));
  options.exact_size = section.Bool("exact_size", options.exact_size);
  options.color =
      section.Choice("color", "bgr", {"bgr", "gray"}) == "gray" ? OutputColor::kGray : OutputColor::kBgr;
  options.yuv_range =
      section.Choice("yuv_range", "video", {"video", "full"}) == "full" ? YuvRange::kFull : YuvRange::kVideo;
  options.use_libv4l2 = section.Bool("libv4l2", options.use_libv4l2);
  options.stall_timeout = section.Duration("stall_timeout_s", options.stall_timeout, 0.1, 60);
  options.reconnect_interval = section.Duration("reconnect_interval_s", options.reconnect_interval, 0.1, 60);
  return CheckedOptions(section, options);
}

V4l2Camera::V4l2Camera(V4l2CameraOptions options, std::shared_ptr<V4l2Syscalls> syscalls,
                       std::shared_ptr<Clock> clock)
    : Camera("v4l2"),
      options_(std::move(options)),
      sys_(std::move(syscalls)),
      clock_(std::move(clock)),
      name_("v4l2 " + options_.device),
      link_("v4l2", options_.reconnect_interval, clock_,
            {[this] { ConnectDevice(); }, [this] { Disconnect(); }}) {
  options_.Check();
  info_ = CameraInfo{options_.width_px, options_.height_px, options_.rate_hz, 0};
}

V4l2Camera::~V4l2Camera() { Close(); }

int V4l2Camera::Xioctl(unsigned long request, void* argument) {
  int result;
  do {
    result = sys_->Ioctl(fd_, request, argument);
  } while (result == -1 && errno == EINTR);
  return result;
}

void V4l2Camera::Throw(const std::string& what) const { throw DriverError(name_, what); }

void V4l2Camera::Open() {
  std::lock_guard lock(device_mutex_);
  link_.MarkOpen();
  if (fd_ >= 0) return;
  link_.Connect();  // on failure Grab keeps trying
}

void V4l2Camera::Close() {
  std::lock_guard lock(device_mutex_);
  link_.MarkClosed();
  link_.Disconnect();
}

void V4l2Camera::ConnectDevice() {
  fd_ = sys_->Open(options_.device, O_RDWR | O_NONBLOCK);
  if (fd_ < 0)
    Throw(errno == ENOTTY ? "not a V4L2 device" : "cannot open: " + ErrnoText(errno));  // ENOTTY: libv4l2
  v4l2_capability capability{};
  if (Xioctl(VIDIOC_QUERYCAP, &capability) == -1) {
    Throw(errno == EINVAL || errno == ENOTTY ? "not a V4L2 device" : "VIDIOC_QUERYCAP: " + ErrnoText(errno));
  }
  const uint32_t caps = (capability.capabilities & V4L2_CAP_DEVICE_CAPS) != 0 ? capability.device_caps
                                                                              : capability.capabilities;
  const std::string card(reinterpret_cast<const char*>(capability.card),
                         strnlen(reinterpret_cast<const char*>(capability.card), sizeof capability.card));
  if ((caps & V4L2_CAP_VIDEO_CAPTURE) == 0) Throw(card + " is not a video capture device");
  if ((caps & V4L2_CAP_STREAMING) == 0) Throw(card + " does not support streaming I/O");
  Negotiate();
  MapBuffers();
  int type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  if (Xioctl(VIDIOC_STREAMON, &type) == -1) Throw("VIDIOC_STREAMON: " + ErrnoText(errno));
  streaming_ = true;
  Logger("v4l2")->info("{}: {} {}x{} {} at {} frames/s, {} buffers", name_, card, width_px_, height_px_,
                       PixelFormatName(options_.pixel_format), rate_hz_, buffers_.size());
  sequence_.Restart();
  last_frame_time_ = clock_->Now();
  std::lock_guard status(status_mutex_);
  info_ = CameraInfo{width_px_, height_px_, rate_hz_, 0};
  buffer_count_ = static_cast<int>(buffers_.size());
  granted_bytes_per_line_ = bytes_per_line_;
}

void V4l2Camera::Negotiate() {
  // Start from the current format and change only what we need (kernel docs, VIDIOC_G_FMT).
  v4l2_format format{};
  format.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  if (Xioctl(VIDIOC_G_FMT, &format) == -1) Throw("VIDIOC_G_FMT: " + ErrnoText(errno));
  format.fmt.pix.width = static_cast<uint32_t>(options_.width_px);
  format.fmt.pix.height = static_cast<uint32_t>(options_.height_px);
  format.fmt.pix.pixelformat = FourCc(options_.pixel_format);
  format.fmt.pix.field = V4L2_FIELD_NONE;
  format.fmt.pix.bytesperline = 0;  // let the driver choose the padding
  if (Xioctl(VIDIOC_S_FMT, &format) == -1) Throw("VIDIOC_S_FMT: " + ErrnoText(errno));
  // S_FMT adjusts instead of failing: read back what we got.
  if (format.fmt.pix.pixelformat != FourCc(options_.pixel_format)) {
    std::string offered;
    for (uint32_t index = 0;; ++index) {
      v4l2_fmtdesc description{};
      description.index = index;
      description.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
      if (Xioctl(VIDIOC_ENUM_FMT, &description) == -1) break;
      offered += (offered.empty() ? "" : ", ") + FourCcText(description.pixelformat);
    }
    Throw("the camera does not offer " + FourCcText(FourCc(options_.pixel_format)) + " (it offers " +
          (offered.empty() ? std::string("nothing it will list") : offered) + ")");
  }
  width_px_ = static_cast<int>(format.fmt.pix.width);
  height_px_ = static_cast<int>(format.fmt.pix.height);
  if (width_px_ != options_.width_px || height_px_ != options_.height_px) {
    const std::string message = "the driver adjusted " + std::to_string(options_.width_px) + "x" +
                                std::to_string(options_.height_px) + " to " + std::to_string(width_px_) +
                                "x" + std::to_string(height_px_);
    if (options_.exact_size) Throw(message + " (exact_size is set)");
    Logger("v4l2")->warn("{}: {}", name_, message);
  }
  const auto layout = LayoutOf(options_.pixel_format);
  if (layout && width_px_ % WidthMultiple(*layout) != 0)
    Throw("the driver chose an odd width for a 4:2:2 format");
  bytes_per_line_ = format.fmt.pix.bytesperline;
  if (layout && bytes_per_line_ < PackedLineBytes(*layout, width_px_)) {
    bytes_per_line_ = static_cast<uint32_t>(PackedLineBytes(*layout, width_px_));  // buggy drivers report 0
  }

  rate_hz_ = options_.rate_hz;
  v4l2_streamparm parameters{};
  parameters.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  if (Xioctl(VIDIOC_G_PARM, &parameters) == -1 ||
      (parameters.parm.capture.capability & V4L2_CAP_TIMEPERFRAME) == 0) {
    if (options_.rate_hz > 0) Logger("v4l2")->warn("{}: the driver cannot set the frame rate", name_);
    return;
  }
  if (options_.rate_hz > 0) {
    parameters.parm.capture.timeperframe.numerator = 1000;
    parameters.parm.capture.timeperframe.denominator =
        static_cast<uint32_t>(std::lround(options_.rate_hz * 1000));
    if (Xioctl(VIDIOC_S_PARM, &parameters) == -1) Throw("VIDIOC_S_PARM: " + ErrnoText(errno));
  }
  const v4l2_fract period = parameters.parm.capture.timeperframe;
  if (period.numerator != 0 && period.denominator != 0) {
    rate_hz_ = static_cast<double>(period.denominator) / period.numerator;
    if (options_.rate_hz > 0 && std::abs(rate_hz_ - options_.rate_hz) > 0.01 * options_.rate_hz) {
      Logger("v4l2")->warn("{}: asked for {} frames/s, the driver gives {}", name_, options_.rate_hz,
                           rate_hz_);
    }
  }
}

void V4l2Camera::MapBuffers() {
  v4l2_requestbuffers request{};
  request.count = static_cast<uint32_t>(options_.buffers);
  request.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  request.memory = V4L2_MEMORY_MMAP;
  if (Xioctl(VIDIOC_REQBUFS, &request) == -1) {
    Throw(errno == EINVAL ? "the driver does not support mmap streaming"
                          : "VIDIOC_REQBUFS: " + ErrnoText(errno));
  }
  // The driver may grant fewer or more than asked: use its count.
  if (request.count < 2)
    Throw("the driver granted " + std::to_string(request.count) + " buffers; 2 are needed");
  auto mmap_buffer = [](uint32_t index) {
    v4l2_buffer buffer{};
    buffer.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    buffer.memory = V4L2_MEMORY_MMAP;
    buffer.index = index;
    return buffer;
  };
  for (uint32_t index = 0; index < request.count; ++index) {
    v4l2_buffer buffer = mmap_buffer(index);
    if (Xioctl(VIDIOC_QUERYBUF, &buffer) == -1) Throw("VIDIOC_QUERYBUF: " + ErrnoText(errno));
    void* start = sys_->Mmap(buffer.length, fd_, buffer.m.offset);
    if (start == MAP_FAILED) Throw("mmap of buffer " + std::to_string(index) + ": " + ErrnoText(errno));
    buffers_.push_back(Buffer{start, buffer.length});
  }
  for (uint32_t index = 0; index < request.count; ++index) {
    v4l2_buffer buffer = mmap_buffer(index);
    if (Xioctl(VIDIOC_QBUF, &buffer) == -1) Throw("VIDIOC_QBUF: " + ErrnoText(errno));
  }
}

void V4l2Camera::Disconnect() {
  if (fd_ < 0) return;
  // Best effort, in the kernel example's order; the device may be gone already.
  if (streaming_) {
    int type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    Xioctl(VIDIOC_STREAMOFF, &type);
    streaming_ = false;
  }
  for (const Buffer& buffer : buffers_) sys_->Munmap(buffer.start, buffer.length);
  if (!buffers_.empty()) {
    v4l2_requestbuffers release{};
    release.count = 0;
    release.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    release.memory = V4L2_MEMORY_MMAP;
    Xioctl(VIDIOC_REQBUFS, &release);
  }
  buffers_.clear();
  sys_->Close(fd_);
  fd_ = -1;
}

void V4l2Camera::Fail(const std::string& what) {
  link_.Lost(name_ + ": " + what);
  Throw(what);
}

std::optional<Frame> V4l2Camera::Grab(Seconds timeout) {
  std::lock_guard lock(device_mutex_);
  if (!link_.open()) Throw("not open");
  if (fd_ < 0) return GrabDisconnected(timeout);
  return GrabStreaming(timeout);
}

std::optional<Frame> V4l2Camera::GrabDisconnected(Seconds timeout) {
  const Seconds deadline = clock_->Now() + timeout;
  if (!link_.ReconnectBefore(deadline)) return std::nullopt;
  Logger("v4l2")->info("{}: camera reconnected", name_);
  return GrabStreaming(deadline - clock_->Now());
}

bool V4l2Camera::Dequeue(v4l2_buffer* buffer) {
  *buffer = v4l2_buffer{};
  buffer->type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  buffer->memory = V4L2_MEMORY_MMAP;
  if (Xioctl(VIDIOC_DQBUF, buffer) == 0) {
    if (buffer->index >= buffers_.size())
      Fail("the driver returned buffer index " + std::to_string(buffer->index));
    return true;
  }
  // EAGAIN: nothing ready yet. EIO: a transient capture error the kernel example ignores.
  if (errno == EAGAIN || errno == EIO) return false;
  Fail("VIDIOC_DQBUF: " + ErrnoText(errno));
}

void V4l2Camera::Requeue(v4l2_buffer* buffer) {
  if (Xioctl(VIDIOC_QBUF, buffer) == -1) Fail("VIDIOC_QBUF: " + ErrnoText(errno));
}

cv::Mat V4l2Camera::Decode(const v4l2_buffer& buffer) const {
  const auto* data = static_cast<const uint8_t*>(buffers_[buffer.index].start);
  const size_t used = buffer.bytesused != 0
                          ? std::min<size_t>(buffer.bytesused, buffers_[buffer.index].length)
                          : buffers_[buffer.index].length;
  if (options_.pixel_format == V4l2PixelFormat::kMjpeg) {
    const cv::Mat encoded(1, static_cast<int>(used), CV_8UC1, const_cast<uint8_t*>(data));
    try {
      return cv::imdecode(encoded,
                          options_.color == OutputColor::kGray ? cv::IMREAD_GRAYSCALE : cv::IMREAD_COLOR);
    } catch (const cv::Exception& e) {
      Logger("v4l2")->debug("{}: dropping an undecodable MJPEG frame: {}", name_, e.what());
      return cv::Mat();
    }
  }
  try {
    return ConvertToImage(
        RawImage{data, used, width_px_, height_px_, bytes_per_line_, *LayoutOf(options_.pixel_format)},
        options_.color, options_.yuv_range);
  } catch (const ImageConversionError& e) {
    Logger("v4l2")->debug("{}: dropping a short frame: {}", name_, e.what());
    return cv::Mat();
  }
}

Frame V4l2Camera::ToFrame(const v4l2_buffer& buffer, uint32_t drained, const cv::Mat& image) {
  Frame frame;
  frame.image = image;
  const Seconds now = clock_->Now();
  if ((buffer.flags & V4L2_BUF_FLAG_TIMESTAMP_MASK) == V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC) {
    const Seconds stamped(static_cast<double>(buffer.timestamp.tv_sec) + buffer.timestamp.tv_usec * 1e-6);
    frame.timestamp = now - std::max(Seconds(0), sys_->MonotonicNow() - stamped);
  } else {
    frame.timestamp = now;  // the driver gives no usable time
  }
  // The driver's sequence counter skips frames it dropped for want of a free buffer.
  std::optional<uint64_t> counted;
  if (buffer.sequence > last_driver_sequence_) counted = buffer.sequence - last_driver_sequence_;
  frame.sequence = sequence_.Next(drained, counted);
  last_driver_sequence_ = buffer.sequence;
  last_frame_time_ = now;
  return frame;
}

std::optional<Frame> V4l2Camera::GrabStreaming(Seconds timeout) {
  const Seconds deadline = clock_->Now() + timeout;
  while (true) {
    v4l2_buffer buffer{};
    if (!Dequeue(&buffer)) {
      const Seconds now = clock_->Now();
      if (now - last_frame_time_ > options_.stall_timeout) {
        Fail("no frame for " + std::to_string((now - last_frame_time_).count()) + " s");
      }
      if (now >= deadline) return std::nullopt;
      const int ready = sys_->WaitReadable(
          fd_, std::min(deadline, last_frame_time_ + options_.stall_timeout) - now + Seconds(1e-3));
      if (ready == -1 && errno != EINTR) Fail("select: " + ErrnoText(errno));
      continue;
    }
    // Newest-frame policy: hand back every buffer that has a newer one behind it.
    uint32_t drained = 0;
    v4l2_buffer newer{};
    while (Dequeue(&newer)) {
      Requeue(&buffer);
      buffer = newer;
      ++drained;
    }
    cv::Mat image;
    if ((buffer.flags & V4L2_BUF_FLAG_ERROR) == 0) image = Decode(buffer);
    Requeue(&buffer);
    if (image.empty()) continue;  // a damaged frame: wait for the next
    return ToFrame(buffer, drained, image);
  }
}

CameraInfo V4l2Camera::Info() const { return LockedCopy(status_mutex_, info_); }

DeviceHealth V4l2Camera::Health() const { return link_.Health(); }

int V4l2Camera::BufferCount() const { return LockedCopy(status_mutex_, buffer_count_); }

uint32_t V4l2Camera::BytesPerLine() const { return LockedCopy(status_mutex_, granted_bytes_per_line_); }

uint64_t V4l2Camera::FramesDrained() const { return sequence_.drained(); }

}  // namespace robotd::drivers
