#pragma once
// SerialPort over a POSIX termios file descriptor (pseudo-terminals). Only serial_port.cc
// includes this.
#include <memory>

#include "drivers/serial/serial_port.h"

namespace robotd::drivers::internal {

std::unique_ptr<SerialPort> OpenTermiosPort(const SerialPortOptions& options);

// The termios speed constant for a baud rate; throws SerialError for a rate termios lacks.
unsigned TermiosSpeed(int baud, const std::string& path);

}  // namespace robotd::drivers::internal
