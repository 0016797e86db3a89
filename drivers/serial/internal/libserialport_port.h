#pragma once
// SerialPort over libserialport (real serial devices). Only serial_port.cc includes this.
#include <memory>

#include "drivers/serial/serial_port.h"

namespace robotd::drivers::internal {

std::unique_ptr<SerialPort> OpenLibSerialPort(const SerialPortOptions& options);

}  // namespace robotd::drivers::internal
