#pragma once
// The thin seam between the V4L2 driver and the kernel: the system calls the driver makes, with
// the C API's own conventions (-1 and errno on failure), nothing more. The real implementation
// calls the kernel directly or through libv4l2; tests use a fake V4L2 device, so the driver's
// logic (format negotiation, buffer handling, EINTR/EAGAIN, reconnect) runs without a camera.
#include <memory>
#include <string>

#include "core/clock.h"

namespace robotd::drivers {

class V4l2Syscalls {
 public:
  virtual ~V4l2Syscalls() = default;
  virtual int Open(const std::string& path, int flags) = 0;              // open(2): fd or -1
  virtual int Close(int fd) = 0;                                         // close(2)
  virtual int Ioctl(int fd, unsigned long request, void* argument) = 0;  // ioctl(2): -1 and errno
  // mmap(2) of a capture buffer (PROT_READ | PROT_WRITE, MAP_SHARED): MAP_FAILED and errno.
  virtual void* Mmap(size_t length, int fd, int64_t offset) = 0;
  virtual int Munmap(void* address, size_t length) = 0;
  // select(2) for readability: > 0 ready, 0 timed out, -1 and errno (EINTR included).
  virtual int WaitReadable(int fd, Seconds timeout) = 0;
  // CLOCK_MONOTONIC: the time base of buffers flagged V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC.
  virtual Seconds MonotonicNow() const = 0;
};

// Plain Linux system calls, or libv4l2's wrappers (v4l2_open, v4l2_ioctl, v4l2_mmap, ...), which
// also offer formats the camera lacks by converting in user space.
std::unique_ptr<V4l2Syscalls> MakeLinuxV4l2Syscalls(bool use_libv4l2);

}  // namespace robotd::drivers
