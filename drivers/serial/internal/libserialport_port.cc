#include "drivers/serial/internal/libserialport_port.h"

#include <libserialport.h>
#include <poll.h>

#include <algorithm>
#include <cmath>

namespace robotd::drivers::internal {
namespace {

// libserialport treats a timeout of 0 ms as "wait forever": never pass it.
unsigned TimeoutMs(Seconds timeout) {
  return static_cast<unsigned>(std::max(1.0, std::ceil(timeout.count() * 1000.0)));
}

class LibSerialPort final : public SerialPort {
 public:
  LibSerialPort(const SerialPortOptions& options) : path_(options.path) {
    Check(sp_get_port_by_name(path_.c_str(), &port_), "look up the port");
    if (sp_open(port_, SP_MODE_READ_WRITE) != SP_OK) {
      const std::string reason = ErrorText(SP_ERR_FAIL);
      sp_free_port(port_);
      throw SerialError(path_, "cannot open: " + reason);
    }
    try {
      Check(sp_set_baudrate(port_, options.baud), "set baud " + std::to_string(options.baud));
      Check(sp_set_bits(port_, 8), "set 8 data bits");
      Check(sp_set_parity(port_, SP_PARITY_NONE), "set no parity");
      Check(sp_set_stopbits(port_, 1), "set 1 stop bit");
      Check(sp_set_flowcontrol(port_, SP_FLOWCONTROL_NONE), "switch flow control off");
    } catch (...) {
      sp_close(port_);
      sp_free_port(port_);
      throw;
    }
  }
  ~LibSerialPort() override {
    sp_close(port_);
    sp_free_port(port_);
  }

  const std::string& Path() const override { return path_; }

  void Write(std::span<const uint8_t> bytes, Seconds timeout) override {
    if (bytes.empty()) return;
    const sp_return written = sp_blocking_write(port_, bytes.data(), bytes.size(), TimeoutMs(timeout));
    if (written < 0) throw SerialError(path_, "write failed: " + ErrorText(written));
    if (static_cast<size_t>(written) < bytes.size()) {
      throw SerialError(path_, "write timed out (" + std::to_string(written) + " of " +
                                   std::to_string(bytes.size()) + " bytes sent)");
    }
  }

  size_t Read(std::span<uint8_t> buffer, Seconds timeout) override {
    const sp_return got = sp_blocking_read_next(port_, buffer.data(), buffer.size(), TimeoutMs(timeout));
    if (got < 0) throw SerialError(path_, "read failed: " + ErrorText(got));
    if (got == 0) ThrowIfHungUp();
    return static_cast<size_t>(got);
  }

  void DiscardInput() override { sp_flush(port_, SP_BUF_INPUT); }

 private:
  // A USB adapter that was unplugged reads as end-of-file, which libserialport reports as a
  // timeout; the fd's poll flags tell the two apart.
  void ThrowIfHungUp() {
    int fd = -1;
    if (sp_get_port_handle(port_, &fd) != SP_OK || fd < 0) return;
    pollfd entry{fd, POLLIN, 0};
    if (::poll(&entry, 1, 0) > 0 && (entry.revents & (POLLHUP | POLLERR | POLLNVAL)) != 0) {
      throw SerialError(path_, "the device hung up (unplugged?)");
    }
  }
  void Check(sp_return result, const std::string& what) {
    if (result != SP_OK) throw SerialError(path_, "cannot " + what + ": " + ErrorText(result));
  }
  static std::string ErrorText(sp_return result) {
    switch (result) {
      case SP_ERR_ARG: return "invalid argument (is this a serial device?)";
      case SP_ERR_MEM: return "out of memory";
      case SP_ERR_SUPP: return "not supported by this device or OS";
      default: {
        char* message = sp_last_error_message();
        std::string text = message != nullptr ? message : "unknown error";
        sp_free_error_message(message);
        return text;
      }
    }
  }

  std::string path_;
  sp_port* port_ = nullptr;
};

}  // namespace

std::unique_ptr<SerialPort> OpenLibSerialPort(const SerialPortOptions& options) {
  return std::make_unique<LibSerialPort>(options);
}

}  // namespace robotd::drivers::internal
