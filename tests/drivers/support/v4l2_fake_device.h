#pragma once
// A fake V4L2 capture device behind the system-call seam: it answers the ioctls a streaming
// client uses the way the kernel documents them (S_FMT adjusts, REQBUFS grants its own count,
// DQBUF says EAGAIN when empty, STREAMOFF empties the queues), fills buffers in fake time, and
// injects faults (EINTR, EIO, error-flagged and short buffers, unplugging).
#include <linux/videodev2.h>

#include <deque>
#include <memory>
#include <mutex>
#include <string>
#include <utility>
#include <vector>

#include "core/clock.h"
#include "drivers/v4l2/v4l2_syscalls.h"
#include "support/stepping_clock.h"

namespace robotd::drivers::fakes {

struct FakeV4l2Spec {
  std::string path = "/dev/video0";
  std::string card = "Fake UVC Camera";
  uint32_t device_caps = V4L2_CAP_VIDEO_CAPTURE | V4L2_CAP_STREAMING;
  std::vector<uint32_t> formats = {V4L2_PIX_FMT_YUYV, V4L2_PIX_FMT_MJPEG};
  std::vector<std::pair<int, int>> sizes = {{640, 480}, {320, 240}};  // S_FMT picks the nearest
  uint32_t line_padding = 0;  // bytes after each line (bytesperline > width * 2)
  uint32_t min_buffers = 2;
  uint32_t max_buffers = 8;
  bool timeperframe = true;
  std::vector<double> rates = {30, 15};  // S_PARM picks the nearest
  bool monotonic_timestamps = true;
};

class FakeV4l2Device final : public V4l2Syscalls {
 public:
  static constexpr double kMonotonicOffset = 1000;  // CLOCK_MONOTONIC at fake clock 0, s

  explicit FakeV4l2Device(FakeV4l2Spec spec = {});
  std::shared_ptr<test_support::SteppingClock> clock() const { return clock_; }

  // V4l2Syscalls
  int Open(const std::string& path, int flags) override;
  int Close(int fd) override;
  int Ioctl(int fd, unsigned long request, void* argument) override;
  void* Mmap(size_t length, int fd, int64_t offset) override;
  int Munmap(void* address, size_t length) override;
  int WaitReadable(int fd, Seconds timeout) override;
  Seconds MonotonicNow() const override;

  // The camera's side: `count` frames now (each takes a free buffer or is dropped).
  void Deliver(int count);
  void SetAutoRate(double hz);  // frames arrive by themselves while streaming
  void FailNextIoctlsWithEintr(int count);
  void FailNextSelectWithEintr();
  void FailNextDequeueWithEio();
  void MarkNextFrameBroken();  // V4L2_BUF_FLAG_ERROR
  void MakeNextFrameShort();   // bytesused smaller than the image
  void Unplug();
  void Replug();

  std::vector<std::string> Calls() const;
  int CountCalls(const std::string& name) const;
  int QueuedBuffers() const;  // owned by the driver, waiting to be filled
  int MappedBuffers() const;
  int OpenDescriptors() const;
  bool Streaming() const;

 private:
  enum class State { kUser, kQueued, kDone };
  struct Buffer {
    std::vector<uint8_t> memory;
    bool mapped = false;
    State state = State::kUser;
    uint32_t bytesused = 0;
    uint32_t sequence = 0;
    uint32_t flags = 0;
    Seconds timestamp{0};
  };
  int Fail(int error);
  int IoctlLocked(unsigned long request, void* argument);
  void FillLocked();
  size_t ImageBytesLocked() const;

  const FakeV4l2Spec spec_;
  std::shared_ptr<test_support::SteppingClock> clock_ = std::make_shared<test_support::SteppingClock>();
  mutable std::mutex mutex_;
  std::vector<std::string> calls_;
  int open_fds_ = 0;
  bool unplugged_ = false;
  int eintr_budget_ = 0;
  bool select_eintr_ = false;
  bool eio_next_ = false;
  bool broken_next_ = false;
  bool short_next_ = false;
  v4l2_pix_format format_{};
  v4l2_fract period_{1, 30};
  std::vector<Buffer> buffers_;
  std::deque<uint32_t> done_;
  bool streaming_ = false;
  uint32_t driver_sequence_ = 0;
  double auto_rate_hz_ = 0;
  Seconds next_auto_frame_{0};
};

// The gray level of the frame with driver sequence `n`.
uint8_t FakeV4l2Luma(uint32_t n);

}  // namespace robotd::drivers::fakes
