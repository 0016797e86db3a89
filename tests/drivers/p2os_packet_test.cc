#include "drivers/p2os/p2os_packet.h"

#include <gtest/gtest.h>

namespace robotd::drivers::p2os {
namespace p2os_packet_test {

// Computed by hand from the P2OS manual's checksum rule (docs/hardware.md, P2OS test vectors).
TEST(P2osPacket, ManualTestVectors) {
  EXPECT_EQ(CommandPacket(kPulse), (Bytes{0xfa, 0xfb, 0x03, 0x00, 0x00, 0x00}));
  EXPECT_EQ(CommandPacket(kOpen), (Bytes{0xfa, 0xfb, 0x03, 0x01, 0x00, 0x01}));
  EXPECT_EQ(CommandPacket(kClose), (Bytes{0xfa, 0xfb, 0x03, 0x02, 0x00, 0x02}));
  EXPECT_EQ(CommandPacket(kEnable, 1), (Bytes{0xfa, 0xfb, 0x06, 0x04, 0x3b, 0x01, 0x00, 0x05, 0x3b}));
  EXPECT_EQ(CommandPacket(kVel, 200), (Bytes{0xfa, 0xfb, 0x06, 0x0b, 0x3b, 0xc8, 0x00, 0xd3, 0x3b}));
  EXPECT_EQ(CommandPacket(kVel, -200), (Bytes{0xfa, 0xfb, 0x06, 0x0b, 0x1b, 0xc8, 0x00, 0xd3, 0x1b}));
  EXPECT_EQ(CommandPacket(kRVel, 30), (Bytes{0xfa, 0xfb, 0x06, 0x15, 0x3b, 0x1e, 0x00, 0x33, 0x3b}));
  EXPECT_EQ(CommandPacket(kStop), (Bytes{0xfa, 0xfb, 0x03, 0x1d, 0x00, 0x1d}));
}

TEST(P2osPacket, ChecksumPairsBytesAndXorsAnOddOne) {
  const uint8_t even[] = {0x12, 0x34, 0xff, 0xff};
  EXPECT_EQ(Checksum(even), static_cast<uint16_t>((0x1234 + 0xffff) & 0xffff));
  const uint8_t odd[] = {0x12, 0x34, 0x56};
  EXPECT_EQ(Checksum(odd), 0x1234 ^ 0x56);
}

TEST(P2osPacket, StringAndArgumentLimits) {
  EXPECT_EQ(StringCommandPacket(15, "ab"), Frame(Bytes{15, 0x2b, 2, 'a', 'b'}));
  EXPECT_THROW(CommandPacket(kVel, 70000), std::out_of_range);
  EXPECT_THROW(Frame(Bytes{}), std::invalid_argument);
  EXPECT_THROW(Frame(Bytes(kMaxDataBytes + 1, 0)), std::invalid_argument);
  EXPECT_NO_THROW(Frame(Bytes(kMaxDataBytes, 0)));
}

TEST(P2osPacket, Vel2MirrorsAriaPacking) {
  EXPECT_EQ(Vel2Argument(5, 3), 0x0503);
  // A negative left wheel makes the short negative: sent as 0x1B and magnitude.
  EXPECT_EQ(Vel2Argument(-5, 3), static_cast<int16_t>(0xFB03));
  EXPECT_EQ(CommandPacket(kVel2, Vel2Argument(-5, 3))[4], kArgNegative);
  EXPECT_EQ(Vel2Argument(200, -300), static_cast<int16_t>(0x7F80));  // clamped to 127 / -128
  for (int left : {-128, -7, 0, 9, 127}) {
    for (int right : {-128, -1, 0, 1, 127}) {
      const auto packet = CommandPacket(kVel2, Vel2Argument(left, right));
      const auto decoded = DecodeCommand(std::span<const uint8_t>(packet).subspan(3, packet.size() - 5));
      ASSERT_TRUE(decoded && decoded->integer);
      EXPECT_EQ(SplitVel2Argument(*decoded->integer), std::make_pair(left, right));
    }
  }
}

TEST(P2osPacket, DecodesWhatItEncodes) {
  const Bytes packet = CommandPacket(kVel, -1234);
  const auto decoded = DecodeCommand(std::span<const uint8_t>(packet).subspan(3, packet.size() - 5));
  ASSERT_TRUE(decoded.has_value());
  EXPECT_EQ(decoded->command, kVel);
  EXPECT_EQ(decoded->integer, -1234);
  EXPECT_FALSE(DecodeCommand(Bytes{}).has_value());
}

TEST(P2osPacket, ReceiverResyncsAfterNoiseAndRejectsBadChecksums) {
  PacketReceiver receiver;
  Bytes stream = {0x00, 0xfa, 0x13, 0xfa};  // noise, including a lone header byte
  const Bytes vel = CommandPacket(kVel, 200);
  Bytes bad = CommandPacket(kRVel, 30);
  bad.back() ^= 1;
  const Bytes stop = CommandPacket(kStop);
  for (const Bytes* part : std::initializer_list<const Bytes*>{&vel, &bad, &stop}) {
    stream.insert(stream.end(), part->begin(), part->end());
  }
  stream.insert(stream.end(), {0xfa, 0xfb, 0x01});  // impossible count
  stream.insert(stream.end(), vel.begin(), vel.end());
  // Fed one byte at a time, as a slow line delivers it.
  std::vector<Bytes> packets;
  for (uint8_t byte : stream) {
    for (auto& p : receiver.Feed(std::span<const uint8_t>(&byte, 1))) packets.push_back(p);
  }
  ASSERT_EQ(packets.size(), 3u);
  EXPECT_EQ(packets[0], (Bytes{0x0b, 0x3b, 0xc8, 0x00}));
  EXPECT_EQ(packets[1], (Bytes{0x1d}));
  EXPECT_EQ(packets[2], (Bytes{0x0b, 0x3b, 0xc8, 0x00}));
  EXPECT_EQ(receiver.rejected(), 2u);
}

TEST(P2osPacket, NoiseThatLooksLikeAHeaderDoesNotSwallowGoodPackets) {
  PacketReceiver receiver;
  Bytes stream = {0xfa, 0xfb, 0x10};  // a fake header claiming 16 bytes
  const Bytes stop = CommandPacket(kStop);
  const Bytes vel = CommandPacket(kVel, -200);
  stream.insert(stream.end(), stop.begin(), stop.end());
  stream.insert(stream.end(), vel.begin(), vel.end());
  stream.insert(stream.end(), {0x01, 0x02, 0x03, 0x04, 0x05});  // the fake packet "ends" here
  const auto packets = receiver.Feed(stream);
  ASSERT_EQ(packets.size(), 2u);
  EXPECT_EQ(packets[0], (Bytes{0x1d}));
  EXPECT_EQ(packets[1], (Bytes{0x0b, 0x1b, 0xc8, 0x00}));
  EXPECT_EQ(receiver.rejected(), 1u);
}

}  // namespace p2os_packet_test
}  // namespace robotd::drivers::p2os
