#pragma once
// P2OS driver options for tests against the pty simulator: every timeout short, so that a
// handshake, a lost link and a reconnect take fractions of a second.
#include <string>

#include "drivers/p2os/p2os_base.h"

namespace robotd::drivers::fakes {

inline P2osOptions FastP2osDriver(const std::string& path) {
  P2osOptions options;
  options.serial.path = path;
  options.sync_step_timeout = Seconds(0.2);
  options.keepalive_period = Seconds(0.1);
  options.sip_timeout = Seconds(0.4);
  options.reconnect_period = Seconds(0.05);
  options.close_delay = Seconds(0.01);
  options.connect_timeout = Seconds(1.0);
  return options;
}

}  // namespace robotd::drivers::fakes
