#include "drivers/p2os/p2os_packet.h"

#include <algorithm>
#include <deque>
#include <stdexcept>

namespace robotd::drivers::p2os {

uint16_t Checksum(std::span<const uint8_t> data) {
  uint32_t sum = 0;
  size_t i = 0;
  for (; i + 1 < data.size(); i += 2) {
    sum += (static_cast<uint32_t>(data[i]) << 8) | data[i + 1];
    sum &= 0xFFFF;
  }
  if (i < data.size()) sum ^= data[i];
  return static_cast<uint16_t>(sum);
}

Bytes Frame(std::span<const uint8_t> data) {
  if (data.empty() || data.size() > kMaxDataBytes) {
    throw std::invalid_argument("P2OS packet data must be 1.." + std::to_string(kMaxDataBytes) + " bytes, got " +
                                std::to_string(data.size()));
  }
  Bytes packet;
  packet.reserve(data.size() + 5);
  packet.push_back(kHeader0);
  packet.push_back(kHeader1);
  packet.push_back(static_cast<uint8_t>(data.size() + 2));
  for (const uint8_t byte : data) packet.push_back(byte);
  const uint16_t sum = Checksum(data);
  packet.push_back(static_cast<uint8_t>(sum >> 8));  // high byte first, unlike arguments
  packet.push_back(static_cast<uint8_t>(sum & 0xFF));
  return packet;
}

Bytes CommandPacket(uint8_t command) {
  const uint8_t data[] = {command};
  return Frame(data);
}

Bytes CommandPacket(uint8_t command, int value) {
  const int magnitude = value < 0 ? -value : value;
  if (magnitude > 0xFFFF) throw std::out_of_range("P2OS int argument " + std::to_string(value) + " does not fit 2 bytes");
  const uint8_t data[] = {command, value < 0 ? kArgNegative : kArgPositive, static_cast<uint8_t>(magnitude & 0xFF),
                          static_cast<uint8_t>(magnitude >> 8)};
  return Frame(data);
}

Bytes StringCommandPacket(uint8_t command, const std::string& text) {
  if (text.size() > kMaxDataBytes - 3) throw std::invalid_argument("P2OS string argument too long");
  Bytes data = {command, kArgString, static_cast<uint8_t>(text.size())};
  data.insert(data.end(), text.begin(), text.end());
  return Frame(data);
}

int Vel2Argument(int left_units, int right_units) {
  const int left = std::clamp(left_units, -128, 127);
  const int right = std::clamp(right_units, -128, 127);
  const auto packed = static_cast<uint16_t>(((left & 0xFF) << 8) | (right & 0xFF));
  return static_cast<int16_t>(packed);
}

std::pair<int, int> SplitVel2Argument(int argument) {
  const auto packed = static_cast<uint16_t>(argument);
  return {static_cast<int8_t>(packed >> 8), static_cast<int8_t>(packed & 0xFF)};
}

std::optional<DecodedCommand> DecodeCommand(std::span<const uint8_t> data) {
  if (data.empty()) return std::nullopt;
  DecodedCommand decoded;
  decoded.command = data[0];
  if (data.size() == 1) return decoded;
  if ((data[1] == kArgPositive || data[1] == kArgNegative) && data.size() >= 4) {
    const int magnitude = data[2] | (data[3] << 8);
    decoded.integer = data[1] == kArgNegative ? -magnitude : magnitude;
    return decoded;
  }
  if (data[1] == kArgString && data.size() >= 3 && data.size() >= 3u + data[2]) {
    decoded.text = std::string(data.begin() + 3, data.begin() + 3 + data[2]);
    return decoded;
  }
  return std::nullopt;
}

std::vector<Bytes> PacketReceiver::Feed(std::span<const uint8_t> bytes) {
  std::vector<Bytes> packets;
  // Bytes of a rejected packet are scanned again from just after its header: line noise that
  // happens to look like a header must not swallow the good packets behind it.
  std::deque<uint8_t> rescan;
  size_t next = 0;
  while (!rescan.empty() || next < bytes.size()) {
    uint8_t byte;
    if (!rescan.empty()) {
      byte = rescan.front();
      rescan.pop_front();
    } else {
      byte = bytes[next++];
    }
    switch (state_) {
      case State::kHeader0:
        if (byte == kHeader0) state_ = State::kHeader1;
        break;
      case State::kHeader1:
        state_ = byte == kHeader1 ? State::kCount : byte == kHeader0 ? State::kHeader1 : State::kHeader0;
        break;
      case State::kCount:
        if (byte < 3 || byte > kMaxDataBytes + 2) {
          ++rejected_;
          state_ = byte == kHeader0 ? State::kHeader1 : State::kHeader0;
          break;
        }
        count_ = byte;
        body_.clear();
        state_ = State::kBody;
        break;
      case State::kBody:
        body_.push_back(byte);
        if (body_.size() == count_) {
          state_ = State::kHeader0;
          const std::span<const uint8_t> data(body_.data(), count_ - 2);
          const uint16_t sum = static_cast<uint16_t>((body_[count_ - 2] << 8) | body_[count_ - 1]);
          if (sum == Checksum(data)) {
            packets.emplace_back(data.begin(), data.end());
          } else {
            ++rejected_;
            rescan.insert(rescan.begin(), body_.begin(), body_.end());
            rescan.push_front(static_cast<uint8_t>(count_));
          }
        }
        break;
    }
  }
  return packets;
}

}  // namespace robotd::drivers::p2os
