#include "tests/drivers/support/v4l2_fake_device.h"

#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/mman.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <opencv2/imgcodecs.hpp>

#include "core/locked_copy.h"

namespace robotd::drivers::fakes {
namespace {
constexpr int kFd = 7;
constexpr int64_t kOffsetStep = 0x100000;
}  // namespace

uint8_t FakeV4l2Luma(uint32_t n) { return static_cast<uint8_t>(20 + (n * 11) % 200); }

FakeV4l2Device::FakeV4l2Device(FakeV4l2Spec spec) : spec_(std::move(spec)) {
  format_.width = 320;
  format_.height = 240;
  format_.pixelformat = spec_.formats.front();
  format_.field = V4L2_FIELD_NONE;
  format_.bytesperline = 320 * 2;
  format_.sizeimage = 320 * 2 * 240;
}

int FakeV4l2Device::Fail(int error) {
  errno = error;
  return -1;
}

int FakeV4l2Device::Open(const std::string& path, int flags) {
  std::lock_guard lock(mutex_);
  calls_.push_back("open");
  if (unplugged_ || path != spec_.path) return Fail(ENOENT);
  EXPECT_TRUE(flags & O_NONBLOCK) << "the driver must open non-blocking";
  EXPECT_EQ(open_fds_, 0) << "opened twice";
  ++open_fds_;
  return kFd;
}

int FakeV4l2Device::Close(int fd) {
  std::lock_guard lock(mutex_);
  calls_.push_back("close");
  EXPECT_EQ(fd, kFd);
  for (const Buffer& b : buffers_) EXPECT_FALSE(b.mapped) << "closed with a buffer still mapped";
  --open_fds_;
  streaming_ = false;
  buffers_.clear();
  done_.clear();
  return 0;
}

size_t FakeV4l2Device::ImageBytesLocked() const { return format_.bytesperline * format_.height; }

int FakeV4l2Device::Ioctl(int fd, unsigned long request, void* argument) {
  std::lock_guard lock(mutex_);
  EXPECT_EQ(fd, kFd);
  if (eintr_budget_ > 0) {
    --eintr_budget_;
    calls_.push_back("EINTR");
    return Fail(EINTR);
  }
  if (unplugged_) return Fail(ENODEV);
  return IoctlLocked(request, argument);
}

int FakeV4l2Device::IoctlLocked(unsigned long request, void* argument) {
  switch (request) {
    case VIDIOC_QUERYCAP: {
      calls_.push_back("QUERYCAP");
      auto* cap = static_cast<v4l2_capability*>(argument);
      *cap = v4l2_capability{};
      std::strncpy(reinterpret_cast<char*>(cap->card), spec_.card.c_str(), sizeof cap->card - 1);
      cap->device_caps = spec_.device_caps;
      cap->capabilities = spec_.device_caps | V4L2_CAP_DEVICE_CAPS;
      return 0;
    }
    case VIDIOC_ENUM_FMT: {
      calls_.push_back("ENUM_FMT");
      auto* desc = static_cast<v4l2_fmtdesc*>(argument);
      if (desc->index >= spec_.formats.size()) return Fail(EINVAL);
      desc->pixelformat = spec_.formats[desc->index];
      return 0;
    }
    case VIDIOC_G_FMT: {
      calls_.push_back("G_FMT");
      auto* f = static_cast<v4l2_format*>(argument);
      if (f->type != V4L2_BUF_TYPE_VIDEO_CAPTURE) return Fail(EINVAL);
      f->fmt.pix = format_;
      return 0;
    }
    case VIDIOC_S_FMT: {
      calls_.push_back("S_FMT");
      if (!buffers_.empty()) return Fail(EBUSY);
      auto* f = static_cast<v4l2_format*>(argument);
      v4l2_pix_format& pix = f->fmt.pix;
      // Adjust, as drivers do: an unknown format becomes the first offered, the size the nearest.
      if (std::find(spec_.formats.begin(), spec_.formats.end(), pix.pixelformat) == spec_.formats.end()) {
        pix.pixelformat = spec_.formats.front();
      }
      auto nearest = *std::min_element(spec_.sizes.begin(), spec_.sizes.end(), [&](auto a, auto b) {
        auto distance = [&](std::pair<int, int> s) {
          return std::abs(s.first - static_cast<int>(pix.width)) +
                 std::abs(s.second - static_cast<int>(pix.height));
        };
        return distance(a) < distance(b);
      });
      pix.width = static_cast<uint32_t>(nearest.first);
      pix.height = static_cast<uint32_t>(nearest.second);
      pix.field = V4L2_FIELD_NONE;
      const bool compressed = pix.pixelformat == V4L2_PIX_FMT_MJPEG;
      pix.bytesperline = compressed ? 0 : pix.width * 2 + spec_.line_padding;
      pix.sizeimage = compressed ? pix.width * pix.height * 2 : pix.bytesperline * pix.height;
      format_ = pix;
      return 0;
    }
    case VIDIOC_G_PARM:
    case VIDIOC_S_PARM: {
      const bool set = request == VIDIOC_S_PARM;
      calls_.push_back(set ? "S_PARM" : "G_PARM");
      auto* p = static_cast<v4l2_streamparm*>(argument);
      if (!spec_.timeperframe) {
        if (set) return Fail(EINVAL);
        p->parm.capture = v4l2_captureparm{};
        return 0;
      }
      if (set) {
        const v4l2_fract asked = p->parm.capture.timeperframe;
        const double hz = static_cast<double>(asked.denominator) / std::max(1u, asked.numerator);
        const double best =
            *std::min_element(spec_.rates.begin(), spec_.rates.end(),
                              [&](double a, double b) { return std::abs(a - hz) < std::abs(b - hz); });
        period_ = v4l2_fract{1, static_cast<uint32_t>(best)};
      }
      p->parm.capture.capability = V4L2_CAP_TIMEPERFRAME;
      p->parm.capture.timeperframe = period_;
      return 0;
    }
    case VIDIOC_REQBUFS: {
      calls_.push_back("REQBUFS");
      auto* r = static_cast<v4l2_requestbuffers*>(argument);
      if (r->memory != V4L2_MEMORY_MMAP) return Fail(EINVAL);
      for (const Buffer& b : buffers_) {
        if (b.mapped) return Fail(EBUSY);
      }
      streaming_ = false;
      done_.clear();
      buffers_.clear();
      if (r->count == 0) return 0;
      r->count = std::clamp(r->count, spec_.min_buffers, spec_.max_buffers);
      buffers_.resize(r->count);
      for (Buffer& b : buffers_) b.memory.assign(format_.sizeimage, 0);
      return 0;
    }
    case VIDIOC_QUERYBUF: {
      calls_.push_back("QUERYBUF");
      auto* b = static_cast<v4l2_buffer*>(argument);
      if (b->index >= buffers_.size()) return Fail(EINVAL);
      b->length = static_cast<uint32_t>(buffers_[b->index].memory.size());
      b->m.offset = static_cast<uint32_t>(b->index * kOffsetStep);
      return 0;
    }
    case VIDIOC_QBUF: {
      calls_.push_back("QBUF");
      auto* b = static_cast<v4l2_buffer*>(argument);
      if (b->index >= buffers_.size() || buffers_[b->index].state != State::kUser) return Fail(EINVAL);
      buffers_[b->index].state = State::kQueued;
      return 0;
    }
    case VIDIOC_DQBUF: {
      calls_.push_back("DQBUF");
      if (!streaming_) return Fail(EINVAL);
      if (eio_next_) {
        eio_next_ = false;
        return Fail(EIO);
      }
      if (done_.empty()) return Fail(EAGAIN);
      const uint32_t index = done_.front();
      done_.pop_front();
      Buffer& buffer = buffers_[index];
      buffer.state = State::kUser;
      auto* b = static_cast<v4l2_buffer*>(argument);
      b->index = index;
      b->bytesused = buffer.bytesused;
      b->flags = buffer.flags;
      b->sequence = buffer.sequence;
      const double t = buffer.timestamp.count();
      b->timestamp.tv_sec = static_cast<time_t>(t);
      b->timestamp.tv_usec = static_cast<suseconds_t>(std::llround((t - std::floor(t)) * 1e6));
      return 0;
    }
    case VIDIOC_STREAMON:
      calls_.push_back("STREAMON");
      if (buffers_.empty()) return Fail(EINVAL);
      streaming_ = true;
      next_auto_frame_ = clock_->Now() + Seconds(auto_rate_hz_ > 0 ? 1.0 / auto_rate_hz_ : 0);
      return 0;
    case VIDIOC_STREAMOFF:
      calls_.push_back("STREAMOFF");
      streaming_ = false;
      done_.clear();
      for (Buffer& b : buffers_) b.state = State::kUser;
      return 0;
    default:
      calls_.push_back("unknown ioctl");
      return Fail(ENOTTY);
  }
}

void* FakeV4l2Device::Mmap(size_t length, int fd, int64_t offset) {
  std::lock_guard lock(mutex_);
  calls_.push_back("mmap");
  EXPECT_EQ(fd, kFd);
  const auto index = static_cast<size_t>(offset / kOffsetStep);
  if (unplugged_ || index >= buffers_.size() || length > buffers_[index].memory.size()) {
    errno = EINVAL;
    return MAP_FAILED;
  }
  buffers_[index].mapped = true;
  return buffers_[index].memory.data();
}

int FakeV4l2Device::Munmap(void* address, size_t) {
  std::lock_guard lock(mutex_);
  calls_.push_back("munmap");
  for (Buffer& b : buffers_) {
    if (b.memory.data() == address) {
      b.mapped = false;
      return 0;
    }
  }
  ADD_FAILURE() << "munmap of an address that is not mapped";
  return Fail(EINVAL);
}

void FakeV4l2Device::FillLocked() {
  const uint32_t n = driver_sequence_++;
  if (!streaming_) return;
  auto free = std::find_if(buffers_.begin(), buffers_.end(),
                           [](const Buffer& b) { return b.state == State::kQueued; });
  if (free == buffers_.end()) return;  // no free buffer: the frame is lost, the sequence moves on
  Buffer& buffer = *free;
  const uint8_t luma = FakeV4l2Luma(n);
  if (format_.pixelformat == V4L2_PIX_FMT_MJPEG) {
    std::vector<uint8_t> jpeg;
    cv::imencode(".jpg",
                 cv::Mat(static_cast<int>(format_.height), static_cast<int>(format_.width), CV_8UC3,
                         cv::Scalar::all(luma)),
                 jpeg);
    std::copy(jpeg.begin(), jpeg.end(), buffer.memory.begin());
    buffer.bytesused = static_cast<uint32_t>(jpeg.size());
  } else {
    for (uint32_t row = 0; row < format_.height; ++row) {
      uint8_t* line = buffer.memory.data() + row * format_.bytesperline;
      for (uint32_t x = 0; x < format_.width * 2; x += 2) {
        line[x] = luma;     // Y
        line[x + 1] = 128;  // U or V
      }
    }
    buffer.bytesused = static_cast<uint32_t>(ImageBytesLocked());
  }
  if (short_next_) buffer.bytesused /= 2;
  short_next_ = false;
  buffer.flags =
      spec_.monotonic_timestamps ? V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC : V4L2_BUF_FLAG_TIMESTAMP_UNKNOWN;
  if (broken_next_) buffer.flags |= V4L2_BUF_FLAG_ERROR;
  broken_next_ = false;
  buffer.sequence = n;
  buffer.timestamp = clock_->Now() + Seconds(kMonotonicOffset);
  buffer.state = State::kDone;
  done_.push_back(static_cast<uint32_t>(free - buffers_.begin()));
}

int FakeV4l2Device::WaitReadable(int fd, Seconds timeout) {
  std::lock_guard lock(mutex_);
  calls_.push_back("select");
  EXPECT_EQ(fd, kFd);
  if (select_eintr_) {
    select_eintr_ = false;
    return Fail(EINTR);
  }
  if (unplugged_ || !done_.empty()) return 1;  // a vanished device reads as "ready" (DQBUF then fails)
  const Seconds now = clock_->Now();
  if (auto_rate_hz_ > 0 && streaming_ && next_auto_frame_ - now <= timeout) {
    clock_->SleepFor(next_auto_frame_ - now);
    next_auto_frame_ += Seconds(1.0 / auto_rate_hz_);
    FillLocked();
    return done_.empty() ? 0 : 1;
  }
  clock_->SleepFor(timeout);
  return 0;
}

Seconds FakeV4l2Device::MonotonicNow() const { return clock_->Now() + Seconds(kMonotonicOffset); }

void FakeV4l2Device::Deliver(int count) {
  std::lock_guard lock(mutex_);
  for (int i = 0; i < count; ++i) FillLocked();
}
void FakeV4l2Device::SetAutoRate(double hz) {
  std::lock_guard lock(mutex_);
  auto_rate_hz_ = hz;
  next_auto_frame_ = clock_->Now() + Seconds(1.0 / hz);
}
void FakeV4l2Device::FailNextIoctlsWithEintr(int count) {
  std::lock_guard lock(mutex_);
  eintr_budget_ = count;
}
void FakeV4l2Device::FailNextSelectWithEintr() {
  std::lock_guard lock(mutex_);
  select_eintr_ = true;
}
void FakeV4l2Device::FailNextDequeueWithEio() {
  std::lock_guard lock(mutex_);
  eio_next_ = true;
}
void FakeV4l2Device::MarkNextFrameBroken() {
  std::lock_guard lock(mutex_);
  broken_next_ = true;
}
void FakeV4l2Device::MakeNextFrameShort() {
  std::lock_guard lock(mutex_);
  short_next_ = true;
}
void FakeV4l2Device::Unplug() {
  std::lock_guard lock(mutex_);
  unplugged_ = true;
}
void FakeV4l2Device::Replug() {
  std::lock_guard lock(mutex_);
  unplugged_ = false;
}

std::vector<std::string> FakeV4l2Device::Calls() const { return LockedCopy(mutex_, calls_); }
int FakeV4l2Device::CountCalls(const std::string& name) const {
  std::lock_guard lock(mutex_);
  return static_cast<int>(std::count(calls_.begin(), calls_.end(), name));
}
int FakeV4l2Device::QueuedBuffers() const {
  std::lock_guard lock(mutex_);
  return static_cast<int>(std::count_if(buffers_.begin(), buffers_.end(),
                                        [](const Buffer& b) { return b.state == State::kQueued; }));
}
int FakeV4l2Device::MappedBuffers() const {
  std::lock_guard lock(mutex_);
  return static_cast<int>(
      std::count_if(buffers_.begin(), buffers_.end(), [](const Buffer& b) { return b.mapped; }));
}
int FakeV4l2Device::OpenDescriptors() const { return LockedCopy(mutex_, open_fds_); }
bool FakeV4l2Device::Streaming() const { return LockedCopy(mutex_, streaming_); }

}  // namespace robotd::drivers::fakes
