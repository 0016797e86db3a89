#pragma once
// A device that can drop and come back: the one reconnect policy of the IIDC and V4L2 cameras,
// the PTU-46 and the P2OS base. The driver supplies the callbacks (connect: open and configure the
// device, throwing DriverError; disconnect: release it, best effort); this class decides when to
// try again (every reconnect interval, camera1394's 1 Hz by default), keeps the health that
// `status` shows (connected, last error, error and reconnect counters) and logs an outage once:
// the first failure as an error, the retries only at debug level.
//
// An outage counts as one error however many attempts it takes; a successful connect after an
// earlier one counts as a reconnect. Thread-safe; the callbacks run on the caller's thread, under
// whatever lock the caller holds (never under this class's own).
#include <functional>
#include <memory>
#include <mutex>
#include <string>

#include "core/clock.h"
#include "drivers/device_health.h"

namespace robotd::drivers {

class ReconnectingDevice {
 public:
  struct Callbacks {
    std::function<void()> connect;     // opens and configures the device; throws DriverError
    std::function<void()> disconnect;  // releases what connect acquired; must not throw
  };

  // `log_name`: the subsystem logger ("iidc", "ptu", ...); `interval`: between attempts.
  ReconnectingDevice(std::string log_name, Seconds interval, std::shared_ptr<Clock> clock,
                     Callbacks callbacks);

  // Between Open() and Close() the device is wanted: a lost link is retried. MarkOpen returns
  // false when it was open already, MarkClosed when it was not (so Open and Close are idempotent).
  bool MarkOpen();
  bool MarkClosed();
  bool open() const;

  // One attempt now. On failure the device is disconnected, the failure recorded, and false
  // returned; a first connection is a success, a later one a reconnect.
  bool TryConnect();
  // TryConnect(), rethrowing the failure (a camera's Open() reports it to its caller).
  void Connect();
  // The link of a connected device failed: disconnects it and records the loss; the next attempt
  // is due one interval from now.
  void Lost(const std::string& reason);
  // An error that keeps the link (a garbled reply, a short packet): counted, shown as last_error.
  void RecordError(const std::string& message);
  // The device recovered from an error that kept the link (a PTU reset): last_error is cleared.
  void ClearError();
  // Close(): disconnects; health says not connected, the counters stay.
  void Disconnect();

  // Whether the interval since the last attempt has passed.
  bool AttemptDue() const;
  // For a Grab() while disconnected: attempts at the interval until clock time `deadline`,
  // sleeping on the clock between; true once connected.
  bool ReconnectBefore(Seconds deadline);

  bool connected() const;
  bool ever_connected() const;
  DeviceHealth Health() const;
  std::string last_error() const;
  // Why the device is not connected, for a command's error: what ended the link (or the first
  // failed attempt of this outage), and the latest attempt's failure when that says something
  // else ("the device hung up; since then: no such device"). last_error() alone when connected.
  std::string OutageReason() const;
  Seconds interval() const { return interval_; }

 private:
  bool Attempt(bool rethrow);
  void RecordFailure(const std::string& message);

  const std::string log_name_;
  const Seconds interval_;
  const std::shared_ptr<Clock> clock_;
  const Callbacks callbacks_;

  mutable std::mutex mutex_;
  DeviceHealth health_;
  bool ever_connected_ = false;
  bool open_ = false;           // between MarkOpen and MarkClosed
  bool in_outage_ = false;      // an error was counted for the current outage
  Seconds last_attempt_{-1e9};  // clock time of the last attempt (or of the loss)
  std::string outage_cause_;    // the loss, or the first failure, of the current outage
};

}  // namespace robotd::drivers
