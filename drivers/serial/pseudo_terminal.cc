#include "drivers/serial/pseudo_terminal.h"

#include <fcntl.h>
#include <poll.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>

#include "drivers/serial/serial_port.h"

namespace robotd::drivers {

PseudoTerminal::PseudoTerminal(std::string link_path) : link_path_(std::move(link_path)) {
  if (!link_path_.empty()) {
    std::error_code error;
    const auto status = std::filesystem::symlink_status(link_path_, error);
    if (std::filesystem::exists(status) && !std::filesystem::is_symlink(status)) {
      throw SerialError(link_path_, "exists and is not a symlink; refusing to replace it");
    }
  }
  OpenPair();
}

PseudoTerminal::~PseudoTerminal() { Hangup(); }

void PseudoTerminal::OpenPair() {
  const int master = ::posix_openpt(O_RDWR | O_NOCTTY | O_CLOEXEC);
  if (master < 0) throw SerialError("pty", std::string("posix_openpt failed: ") + std::strerror(errno));
  char name[128] = {};
  if (::grantpt(master) != 0 || ::unlockpt(master) != 0 || ::ptsname_r(master, name, sizeof name) != 0) {
    const std::string reason = std::strerror(errno);
    ::close(master);
    throw SerialError("pty", "cannot unlock the pty slave: " + reason);
  }
  ::fcntl(master, F_SETFL, ::fcntl(master, F_GETFL) | O_NONBLOCK);
  const int slave = ::open(name, O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (slave < 0) {
    const std::string reason = std::strerror(errno);
    ::close(master);
    throw SerialError(name, "cannot open the pty slave: " + reason);
  }
  // Raw from the start, so nothing is echoed or translated before the client configures it.
  termios settings{};
  if (::tcgetattr(slave, &settings) == 0) {
    ::cfmakeraw(&settings);
    ::tcsetattr(slave, TCSANOW, &settings);
  }
  master_fd_ = master;
  held_slave_fd_ = slave;
  slave_path_ = name;
  if (!link_path_.empty()) {
    const std::string temporary = link_path_ + ".new";
    std::error_code error;
    std::filesystem::remove(temporary, error);
    std::filesystem::create_symlink(slave_path_, temporary, error);
    if (!error) std::filesystem::rename(temporary, link_path_, error);
    if (error) {
      Hangup();
      throw SerialError(link_path_, "cannot link to " + std::string(name) + ": " + error.message());
    }
  }
}

size_t PseudoTerminal::Read(std::span<uint8_t> buffer, Seconds timeout) {
  if (master_fd_ < 0) return 0;
  pollfd entry{master_fd_, POLLIN, 0};
  const int timeout_ms = static_cast<int>(std::max(0.0, std::ceil(timeout.count() * 1000.0)));
  if (::poll(&entry, 1, timeout_ms) <= 0 || (entry.revents & POLLIN) == 0) return 0;
  const ssize_t n = ::read(master_fd_, buffer.data(), buffer.size());
  return n > 0 ? static_cast<size_t>(n) : 0;
}

size_t PseudoTerminal::Write(std::span<const uint8_t> bytes) {
  if (master_fd_ < 0 || bytes.empty()) return 0;
  const ssize_t n = ::write(master_fd_, bytes.data(), bytes.size());
  return n > 0 ? static_cast<size_t>(n) : 0;
}

void PseudoTerminal::Hangup() {
  if (held_slave_fd_ >= 0) ::close(held_slave_fd_);
  if (master_fd_ >= 0) ::close(master_fd_);
  held_slave_fd_ = -1;
  master_fd_ = -1;
  if (!link_path_.empty()) {
    std::error_code error;
    std::filesystem::remove(link_path_, error);
  }
}

void PseudoTerminal::Reopen() {
  Hangup();
  OpenPair();
}

}  // namespace robotd::drivers
