#include "drivers/reconnecting_device.h"

#include <algorithm>
#include <utility>

#include "core/locked_copy.h"
#include "core/logging.h"

namespace robotd::drivers {

ReconnectingDevice::ReconnectingDevice(std::string log_name, Seconds interval, std::shared_ptr<Clock> clock,
                                       Callbacks callbacks)
    : log_name_(std::move(log_name)),
      interval_(interval),
      clock_(std::move(clock)),
      callbacks_(std::move(callbacks)) {}

bool ReconnectingDevice::MarkOpen() {
  std::lock_guard lock(mutex_);
  return !std::exchange(open_, true);
}

bool ReconnectingDevice::MarkClosed() {
  std::lock_guard lock(mutex_);
  return std::exchange(open_, false);
}

bool ReconnectingDevice::open() const { return LockedCopy(mutex_, open_); }

bool ReconnectingDevice::TryConnect() { return Attempt(/*rethrow=*/false); }

void ReconnectingDevice::Connect() { Attempt(/*rethrow=*/true); }

bool ReconnectingDevice::Attempt(bool rethrow) {
  {
    std::lock_guard lock(mutex_);
    last_attempt_ = clock_->Now();
  }
  try {
    callbacks_.connect();
  } catch (const DriverError& error) {
    callbacks_.disconnect();
    RecordFailure(error.what());
    if (rethrow) throw;
    return false;
  }
  std::lock_guard lock(mutex_);
  if (ever_connected_) ++health_.reconnects;
  ever_connected_ = true;
  in_outage_ = false;
  outage_cause_.clear();
  health_.connected = true;
  health_.last_error.clear();
  return true;
}

void ReconnectingDevice::RecordFailure(const std::string& message) {
  std::lock_guard lock(mutex_);
  health_.connected = false;
  health_.last_error = message;
  if (outage_cause_.empty()) outage_cause_ = message;
  if (in_outage_) {
    Logger(log_name_)->debug("still cannot connect: {}", message);
    return;
  }
  in_outage_ = true;
  ++health_.errors;
  Logger(log_name_)->error("cannot connect: {} (retrying every {:.1f} s)", message, interval_.count());
}

void ReconnectingDevice::Lost(const std::string& reason) {
  // The reason is recorded before the driver releases the link, so a command that finds the link
  // gone already finds why in last_error.
  {
    std::lock_guard lock(mutex_);
    last_attempt_ = clock_->Now();
    health_.connected = false;
    health_.last_error = reason;
    ++health_.errors;
    in_outage_ = true;
    outage_cause_ = reason;
  }
  callbacks_.disconnect();
  Logger(log_name_)->error("link lost: {} (reconnecting every {:.1f} s)", reason, interval_.count());
}

void ReconnectingDevice::RecordError(const std::string& message) {
  std::lock_guard lock(mutex_);
  health_.last_error = message;
  ++health_.errors;
}

void ReconnectingDevice::ClearError() {
  std::lock_guard lock(mutex_);
  health_.last_error.clear();
}

void ReconnectingDevice::Disconnect() {
  callbacks_.disconnect();
  std::lock_guard lock(mutex_);
  health_.connected = false;
  outage_cause_.clear();  // closed on purpose: the next outage has a cause of its own
}

bool ReconnectingDevice::AttemptDue() const {
  std::lock_guard lock(mutex_);
  return clock_->Now() - last_attempt_ >= interval_;
}

bool ReconnectingDevice::ReconnectBefore(Seconds deadline) {
  while (true) {
    if (AttemptDue() && TryConnect()) return true;
    const Seconds now = clock_->Now();
    if (now >= deadline) return false;
    Seconds next;
    {
      std::lock_guard lock(mutex_);
      next = last_attempt_ + interval_;
    }
    clock_->SleepFor(std::min(deadline, next) - now);
  }
}

bool ReconnectingDevice::connected() const { return LockedCopy(mutex_, health_.connected); }

bool ReconnectingDevice::ever_connected() const { return LockedCopy(mutex_, ever_connected_); }

DeviceHealth ReconnectingDevice::Health() const { return LockedCopy(mutex_, health_); }

std::string ReconnectingDevice::last_error() const { return LockedCopy(mutex_, health_.last_error); }

std::string ReconnectingDevice::OutageReason() const {
  std::lock_guard lock(mutex_);
  if (health_.connected || outage_cause_.empty()) return health_.last_error;
  if (health_.last_error.empty() || health_.last_error == outage_cause_) return outage_cause_;
  return outage_cause_ + "; since then: " + health_.last_error;
}

}  // namespace robotd::drivers
