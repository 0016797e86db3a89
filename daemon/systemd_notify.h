#pragma once
// sd_notify glue: READY=1 once serving, WATCHDOG=1 while every loop makes progress, STOPPING=1.
// Outside systemd (no NOTIFY_SOCKET) every call does nothing.
#include <chrono>
#include <optional>
#include <string_view>

namespace robotd {

void NotifyReady(std::string_view status);
void NotifyStopping();
void NotifyStatus(std::string_view status);
void NotifyWatchdog();
// The watchdog interval systemd asked for (WatchdogSec=), if any.
std::optional<std::chrono::microseconds> WatchdogInterval();

}  // namespace robotd
