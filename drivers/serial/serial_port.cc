#include "drivers/serial/serial_port.h"

#include <sys/stat.h>
#include <sys/sysmacros.h>

#include <filesystem>

#include "core/options_check.h"
#include "drivers/serial/internal/libserialport_port.h"
#include "drivers/serial/internal/termios_port.h"

namespace robotd::drivers {

void SerialPortOptions::Check() const {
  OptionsCheck("SerialPortOptions").NotEmpty("path", path).InRange("baud", baud, 300, 4000000);
}

SerialPortOptions ReadSerialPortOptions(ConfigSection section, int default_baud) {
  SerialPortOptions options;
  options.path = section.String("port", "");
  if (options.path.empty()) section.Fail("port", "is required (the serial device, e.g. \"/dev/ttyUSB0\")");
  options.baud = static_cast<int>(section.Integer("baud", default_baud, 300, 4000000));
  const std::string backend =
      section.Choice("serial_backend", "auto", {"auto", "libserialport", "termios"});
  options.backend = backend == "libserialport" ? SerialBackend::kLibSerialPort
                    : backend == "termios"     ? SerialBackend::kTermios
                                               : SerialBackend::kAuto;
  return CheckedOptions(section, options);
}

bool IsPseudoTerminal(const std::string& path) {
  std::error_code error;
  const std::filesystem::path target = std::filesystem::canonical(path, error);
  if (error) return false;
  if (target.string().rfind("/dev/pts/", 0) == 0) return true;
  // Unix98 pty slaves have majors 136-143 (Documentation/admin-guide/devices.txt).
  struct stat info {};
  if (::stat(target.c_str(), &info) != 0 || !S_ISCHR(info.st_mode)) return false;
  const unsigned major_number = major(info.st_rdev);
  return major_number >= 136 && major_number <= 143;
}

std::unique_ptr<SerialPort> OpenSerialPort(const SerialPortOptions& options) {
  if (options.path.empty()) throw SerialError("serial port", "no port path given");
  options.Check();
  std::error_code error;
  if (!std::filesystem::exists(options.path, error)) {
    throw SerialError(options.path, "no such device (unplugged, or the simulator is not running?)");
  }
  const bool use_termios = options.backend == SerialBackend::kTermios ||
                           (options.backend == SerialBackend::kAuto && IsPseudoTerminal(options.path));
  if (use_termios) return internal::OpenTermiosPort(options);
  return internal::OpenLibSerialPort(options);
}

}  // namespace robotd::drivers
