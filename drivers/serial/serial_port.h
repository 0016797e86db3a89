#pragma once
// A serial byte stream with timeouts: what the PTU-46 and P2OS drivers talk through.
// Real serial devices (/dev/ttyS*, /dev/ttyUSB*) go through libserialport. Pseudo-terminals (the
// device simulators, or a TCP-to-serial bridge) go through plain POSIX termios, because
// libserialport 0.1.1 (Debian 12) cannot open them: sp_get_port_by_name() looks the name up in
// /sys/class/tty, which has no entry for /dev/pts/N, and sp_open() needs the TIOCMGET modem-line
// ioctl, which a pty does not implement. Both backends behave the same above this interface.
//
// Thread safety: one thread may Read while another Writes (libserialport documents this, and it
// holds for a plain fd); two concurrent Reads or two concurrent Writes are not allowed.
#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "core/clock.h"
#include "core/config_reader.h"
#include "drivers/device_health.h"

namespace robotd::drivers {

// The port failed, vanished or refused to open. device() is the port path.
class SerialError : public DriverError {
 public:
  using DriverError::DriverError;
};

enum class SerialBackend {
  kAuto,           // termios for pseudo-terminals, libserialport for everything else
  kLibSerialPort,  // libserialport only
  kTermios,        // POSIX termios only
};

struct SerialPortOptions {
  std::string path;                           // e.g. /dev/ttyUSB0, or a simulator's pty link
  int baud = 9600;                            // PTU-46 and P2OS factory default (docs/hardware.md)
  SerialBackend backend = SerialBackend::kAuto;
  // Throws std::invalid_argument naming the field (core/options_check.h).
  void Check() const;
};

// Reads `port`, `baud` and `serial_backend` ("auto", "libserialport", "termios") of a driver section.
SerialPortOptions ReadSerialPortOptions(ConfigSection section, int default_baud);

class SerialPort {
 public:
  virtual ~SerialPort() = default;
  virtual const std::string& Path() const = 0;
  // Writes every byte within `timeout`; throws SerialError when that fails.
  virtual void Write(std::span<const uint8_t> bytes, Seconds timeout) = 0;
  // Waits at most `timeout` for input, then returns what is there (up to buffer.size() bytes);
  // 0 means nothing arrived. Throws SerialError when the port failed or hung up (device gone).
  virtual size_t Read(std::span<uint8_t> buffer, Seconds timeout) = 0;
  // Throws away input received but not read yet.
  virtual void DiscardInput() = 0;

  void Write(const std::string& text, Seconds timeout) {
    Write(std::span(reinterpret_cast<const uint8_t*>(text.data()), text.size()), timeout);
  }
};

// Opens and configures the port as 8N1 raw, no flow control, at options.baud.
// Throws SerialError naming the path and the OS's reason.
std::unique_ptr<SerialPort> OpenSerialPort(const SerialPortOptions& options);

// True when `path` (after following symlinks) is a pseudo-terminal slave.
bool IsPseudoTerminal(const std::string& path);

}  // namespace robotd::drivers
