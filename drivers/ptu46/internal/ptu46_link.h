#pragma once
// One open connection to a PTU-46: a serial port plus the reply parser. Sends a command and
// waits for its reply, passing unsolicited limit tokens to a callback. Not thread-safe (the
// driver serializes access).
#include <atomic>
#include <functional>
#include <memory>
#include <string>

#include "core/clock.h"
#include "drivers/ptu46/ptu46_errors.h"
#include "drivers/ptu46/ptu46_protocol.h"
#include "drivers/serial/serial_port.h"

namespace robotd::drivers::ptu46::internal {

class Ptu46Link {
 public:
  // `interrupt` (may be null): while it is true, a command waiting for its reply gives up within
  // a read slice (~50 ms) with a DriverError that is not a Ptu46LinkError (never retried).
  Ptu46Link(std::unique_ptr<SerialPort> port, std::function<void(Axis)> on_limit_hit,
            const std::atomic<bool>* interrupt = nullptr);

  // Sends `command` (e.g. "pp-120 ") and returns the text of its "*" reply.
  // Throws Ptu46Error for a "!" reply, Ptu46LinkError when no reply came within `timeout`,
  // SerialError when the port failed. With `limit_tokens_expected` (the reset, whose reply is
  // "!T!T!P!P*"), limit tokens are part of the reply and not reported.
  std::string Command(const std::string& command, Seconds timeout, bool limit_tokens_expected = false);

 private:
  void Dispatch(const std::vector<UnitEvent>& events, std::optional<Reply>* reply, bool report_limit_hits);
  void DrainStaleInput();

  std::unique_ptr<SerialPort> port_;
  std::function<void(Axis)> on_limit_hit_;
  const std::atomic<bool>* interrupt_;
  ReplyParser parser_;
};

}  // namespace robotd::drivers::ptu46::internal
