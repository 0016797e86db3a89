#pragma once
// P2OS/ARCOS client-server packets, without I/O (Pioneer 2 Operating System manual; ARIA's
// ArRobotPacket; docs/hardware.md, P2OS):
//   0xFA 0xFB, count = N + 2, N data bytes (command or SIP; the first is its number/type),
//   2 checksum bytes.
// Checksum: the data bytes taken in pairs (first byte high) summed into 16 bits; an odd last
// byte is XORed into the low byte; sent high byte first. A packet is at most 200 bytes. Nothing
// is acknowledged: the robot silently drops a packet with a bad checksum, and so do we.
// Integer arguments: a type byte (0x3B positive, 0x1B negative: sign and magnitude), then the
// magnitude as 2 bytes LSB first. Strings: 0x2B, a length byte, the characters.
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace robotd::drivers::p2os {

using Bytes = std::vector<uint8_t>;

// Command numbers (ARIA ArCommands.h, P2OS manual).
enum Command : uint8_t {
  kPulse = 0,  // also SYNC0: the robot reads 0/1/2 by its connection state
  kOpen = 1,   // also SYNC1
  kClose = 2,  // also SYNC2
  kEnable = 4,
  kSetOdometry = 7,
  kVel = 11,
  kConfig = 18,
  kRVel = 21,
  kStop = 29,
  kVel2 = 32,
  kEStop = 55,
};

constexpr uint8_t kHeader0 = 0xFA;
constexpr uint8_t kHeader1 = 0xFB;
constexpr uint8_t kArgPositive = 0x3B;
constexpr uint8_t kArgNegative = 0x1B;
constexpr uint8_t kArgString = 0x2B;
constexpr size_t kMaxPacketBytes = 200;                   // header and checksum included
constexpr size_t kMaxDataBytes = kMaxPacketBytes - 5;     // 2 header + count + 2 checksum

uint16_t Checksum(std::span<const uint8_t> data);
// Header, count, data, checksum. Throws std::invalid_argument when data is empty or too long.
Bytes Frame(std::span<const uint8_t> data);

Bytes CommandPacket(uint8_t command);
// An int argument, sign and magnitude; throws std::out_of_range for a magnitude above 65535
// (the wire's 2 bytes).
Bytes CommandPacket(uint8_t command, int value);
Bytes StringCommandPacket(uint8_t command, const std::string& text);

// VEL2's argument exactly as ARIA's com2Bytes builds it: left wheel in the high byte, right in
// the low byte, each a signed 8-bit count of Vel2Divisor mm/s clamped to [-128, 127]; the 16
// bits read as a short, so a negative left wheel makes the whole int negative (sent as 0x1B +
// magnitude). How the firmware unpacks that is not documented (docs/hardware.md, P2OS: UNCERTAIN).
int Vel2Argument(int left_units, int right_units);
// The inverse, as the simulator applies it: {left, right} in Vel2Divisor units.
std::pair<int, int> SplitVel2Argument(int argument);

// A client command as the robot sees it.
struct DecodedCommand {
  uint8_t command = 0;
  std::optional<int> integer;      // signed value of an int argument
  std::optional<std::string> text; // a string argument
};
std::optional<DecodedCommand> DecodeCommand(std::span<const uint8_t> data);

// Splits a byte stream into checksum-verified packets (their data bytes), resynchronising on
// the header after noise, a bad count or a bad checksum (the model is ARIA's receiver, not ROS
// p2os, whose checksum test accepts almost anything).
class PacketReceiver {
 public:
  std::vector<Bytes> Feed(std::span<const uint8_t> bytes);
  // Forgets a partial packet (after a gap in the stream).
  void Reset() { state_ = State::kHeader0; }
  uint64_t rejected() const { return rejected_; }  // bad count or checksum

 private:
  enum class State { kHeader0, kHeader1, kCount, kBody } state_ = State::kHeader0;
  size_t count_ = 0;
  Bytes body_;
  uint64_t rejected_ = 0;
};

}  // namespace robotd::drivers::p2os
