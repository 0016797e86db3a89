#pragma once
// A pseudo-terminal pair: the device simulators serve the master side, and a driver opens the
// slave side exactly as it would open /dev/ttyUSB0, so the driver's real serial code runs.
// An optional stable link path (a symlink re-pointed on Reopen, as socat's link= option does)
// lets a test unplug the "device" (Hangup) and plug it back in (Reopen) under the same name.
//
// Not thread-safe: the owner serializes calls.
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>

#include "core/clock.h"

namespace robotd::drivers {

class PseudoTerminal {
 public:
  // Throws SerialError when no pty can be allocated or the link cannot be made.
  explicit PseudoTerminal(std::string link_path = "");
  ~PseudoTerminal();
  PseudoTerminal(const PseudoTerminal&) = delete;
  PseudoTerminal& operator=(const PseudoTerminal&) = delete;

  // What a driver should open: the link when there is one, else the slave (/dev/pts/N).
  std::string Path() const { return link_path_.empty() ? slave_path_ : link_path_; }
  std::string SlavePath() const { return slave_path_; }
  bool IsOpen() const { return master_fd_ >= 0; }

  // Master side. Waits at most `timeout` for input; 0 when nothing came or the pty is closed.
  size_t Read(std::span<uint8_t> buffer, Seconds timeout);
  // Never blocks: bytes the pty cannot take now are dropped, as on a line nobody listens to.
  // Returns how many were taken (0 when closed).
  size_t Write(std::span<const uint8_t> bytes);
  size_t Write(const std::string& text) {
    return Write(std::span(reinterpret_cast<const uint8_t*>(text.data()), text.size()));
  }

  // The device vanishes: both ends close, the client's reads fail, the link is removed.
  void Hangup();
  // The device comes back as a new pair; the link (if any) points at it.
  void Reopen();

 private:
  void OpenPair();
  std::string link_path_;
  std::string slave_path_;
  int master_fd_ = -1;
  int held_slave_fd_ = -1;  // keeps the line up while no client has it open
};

}  // namespace robotd::drivers
