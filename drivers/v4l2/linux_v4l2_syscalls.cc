#include <fcntl.h>
#include <libv4l2.h>
#include <sys/ioctl.h>
#include <sys/mman.h>
#include <sys/select.h>
#include <time.h>
#include <unistd.h>

#include <cmath>

#include "drivers/v4l2/v4l2_syscalls.h"

namespace robotd::drivers {
namespace {

class LinuxV4l2Syscalls final : public V4l2Syscalls {
 public:
  explicit LinuxV4l2Syscalls(bool use_libv4l2) : libv4l2_(use_libv4l2) {}

  int Open(const std::string& path, int flags) override {
    return libv4l2_ ? v4l2_open(path.c_str(), flags) : ::open(path.c_str(), flags);
  }
  int Close(int fd) override { return libv4l2_ ? v4l2_close(fd) : ::close(fd); }
  int Ioctl(int fd, unsigned long request, void* argument) override {
    return libv4l2_ ? v4l2_ioctl(fd, request, argument) : ::ioctl(fd, request, argument);
  }
  void* Mmap(size_t length, int fd, int64_t offset) override {
    return libv4l2_ ? v4l2_mmap(nullptr, length, PROT_READ | PROT_WRITE, MAP_SHARED, fd, offset)
                    : ::mmap(nullptr, length, PROT_READ | PROT_WRITE, MAP_SHARED, fd, offset);
  }
  int Munmap(void* address, size_t length) override {
    return libv4l2_ ? v4l2_munmap(address, length) : ::munmap(address, length);
  }
  int WaitReadable(int fd, Seconds timeout) override {
    fd_set readable;
    FD_ZERO(&readable);
    FD_SET(fd, &readable);
    const double seconds = std::max(0.0, timeout.count());
    timeval tv{};
    tv.tv_sec = static_cast<time_t>(seconds);
    tv.tv_usec = static_cast<suseconds_t>((seconds - std::floor(seconds)) * 1e6);
    return ::select(fd + 1, &readable, nullptr, nullptr, &tv);
  }
  Seconds MonotonicNow() const override {
    timespec now{};
    clock_gettime(CLOCK_MONOTONIC, &now);
    return Seconds(static_cast<double>(now.tv_sec) + static_cast<double>(now.tv_nsec) * 1e-9);
  }

 private:
  bool libv4l2_;
};

}  // namespace

std::unique_ptr<V4l2Syscalls> MakeLinuxV4l2Syscalls(bool use_libv4l2) {
  return std::make_unique<LinuxV4l2Syscalls>(use_libv4l2);
}

}  // namespace robotd::drivers
