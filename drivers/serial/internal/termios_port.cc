#include "drivers/serial/internal/termios_port.h"

#include <fcntl.h>
#include <poll.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstring>

namespace robotd::drivers::internal {
namespace {

using SteadyTime = std::chrono::steady_clock::time_point;

int RemainingMs(SteadyTime deadline) {
  const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
  return static_cast<int>(std::max<int64_t>(0, left.count()));
}

SteadyTime DeadlineAfter(Seconds timeout) {
  return std::chrono::steady_clock::now() +
         std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::max(timeout, Seconds(0)));
}

class TermiosPort final : public SerialPort {
 public:
  explicit TermiosPort(const SerialPortOptions& options) : path_(options.path) {
    fd_ = ::open(path_.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
    if (fd_ < 0) throw SerialError(path_, std::string("cannot open: ") + std::strerror(errno));
    termios settings{};
    if (::tcgetattr(fd_, &settings) != 0) Fail("cannot read the terminal settings");
    ::cfmakeraw(&settings);
    settings.c_cflag |= CLOCAL | CREAD;
    settings.c_cflag &= ~(CSTOPB | PARENB | CRTSCTS);
    settings.c_cc[VMIN] = 0;
    settings.c_cc[VTIME] = 0;
    const speed_t speed = TermiosSpeed(options.baud, path_);
    ::cfsetispeed(&settings, speed);
    ::cfsetospeed(&settings, speed);
    if (::tcsetattr(fd_, TCSANOW, &settings) != 0) Fail("cannot set raw 8N1 mode");
  }
  ~TermiosPort() override { ::close(fd_); }

  const std::string& Path() const override { return path_; }

  void Write(std::span<const uint8_t> bytes, Seconds timeout) override {
    const SteadyTime deadline = DeadlineAfter(timeout);
    size_t sent = 0;
    while (sent < bytes.size()) {
      const ssize_t n = ::write(fd_, bytes.data() + sent, bytes.size() - sent);
      if (n > 0) {
        sent += static_cast<size_t>(n);
        continue;
      }
      if (n < 0 && errno != EAGAIN && errno != EINTR) {
        throw SerialError(path_, std::string("write failed: ") + std::strerror(errno));
      }
      pollfd entry{fd_, POLLOUT, 0};
      const int ready = ::poll(&entry, 1, RemainingMs(deadline));
      if (ready == 0) {
        throw SerialError(path_, "write timed out (" + std::to_string(sent) + " of " +
                                     std::to_string(bytes.size()) + " bytes sent)");
      }
      if (ready > 0 && (entry.revents & (POLLHUP | POLLERR | POLLNVAL)) != 0) {
        throw SerialError(path_, "the device hung up");
      }
    }
  }

  size_t Read(std::span<uint8_t> buffer, Seconds timeout) override {
    const SteadyTime deadline = DeadlineAfter(timeout);
    while (true) {
      pollfd entry{fd_, POLLIN, 0};
      const int ready = ::poll(&entry, 1, RemainingMs(deadline));
      if (ready < 0) {
        if (errno == EINTR) continue;
        throw SerialError(path_, std::string("poll failed: ") + std::strerror(errno));
      }
      if (ready == 0) return 0;
      if ((entry.revents & POLLIN) == 0) throw SerialError(path_, "the device hung up");
      const ssize_t n = ::read(fd_, buffer.data(), buffer.size());
      if (n > 0) return static_cast<size_t>(n);
      if (n == 0) throw SerialError(path_, "the device hung up (end of file)");
      if (errno == EAGAIN || errno == EINTR) {
        if (RemainingMs(deadline) == 0) return 0;
        continue;
      }
      throw SerialError(path_, std::string("read failed: ") + std::strerror(errno));
    }
  }

  void DiscardInput() override { ::tcflush(fd_, TCIFLUSH); }

 private:
  [[noreturn]] void Fail(const std::string& what) {
    const std::string reason = std::strerror(errno);
    ::close(fd_);
    throw SerialError(path_, what + ": " + reason);
  }
  std::string path_;
  int fd_ = -1;
};

}  // namespace

unsigned TermiosSpeed(int baud, const std::string& path) {
  switch (baud) {
    case 300: return B300;
    case 1200: return B1200;
    case 2400: return B2400;
    case 4800: return B4800;
    case 9600: return B9600;
    case 19200: return B19200;
    case 38400: return B38400;
    case 57600: return B57600;
    case 115200: return B115200;
    case 230400: return B230400;
    case 460800: return B460800;
    case 921600: return B921600;
    default: throw SerialError(path, "baud " + std::to_string(baud) + " is not a standard termios rate");
  }
}

std::unique_ptr<SerialPort> OpenTermiosPort(const SerialPortOptions& options) {
  return std::make_unique<TermiosPort>(options);
}

}  // namespace robotd::drivers::internal
