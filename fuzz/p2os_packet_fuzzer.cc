// The P2OS packet receiver and SIP parser (drivers/p2os/p2os_packet.h, p2os_sip.h) on the robot's
// byte stream, split into reads anywhere: the same packets whatever the split, each within the
// size limit and with a good checksum (framing it again yields it again), and every packet decoded
// as a command and as a SIP for each known robot without UB.
#include <fuzzer/FuzzedDataProvider.h>

#include <cstdlib>
#include <vector>

#include "drivers/p2os/p2os_packet.h"
#include "drivers/p2os/p2os_sip.h"

using namespace robotd::drivers::p2os;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  FuzzedDataProvider input(data, size);
  std::vector<Bytes> reads;
  while (input.remaining_bytes() > 0) {
    const size_t length = input.ConsumeIntegralInRange<size_t>(0, 256);
    reads.push_back(input.ConsumeBytes<uint8_t>(length));
  }
  PacketReceiver split, whole;
  std::vector<Bytes> by_read;
  Bytes all;
  for (const Bytes& read : reads) {
    for (Bytes& packet : split.Feed(read)) by_read.push_back(std::move(packet));
    all.insert(all.end(), read.begin(), read.end());
  }
  if (whole.Feed(all) != by_read) std::abort();
  static const std::vector<RobotParams> robots = [] {
    std::vector<RobotParams> made;
    for (const std::string& name : KnownSubclasses()) made.push_back(*ParamsForSubclass(name));
    return made;
  }();
  SipOdometry odometry;
  for (const Bytes& packet : by_read) {
    if (packet.empty() || packet.size() > kMaxDataBytes) std::abort();
    PacketReceiver again;
    const std::vector<Bytes> reframed = again.Feed(Frame(packet));
    if (reframed.size() != 1 || reframed[0] != packet) std::abort();
    (void)DecodeCommand(packet);
    for (const RobotParams& params : robots) {
      if (const auto sip = ParseStandardSip(packet, params)) {
        odometry.Update(*sip, params);
        (void)LinearMmPerS(*sip);
        (void)AngularRadPerS(*sip, params);
      }
    }
  }
  (void)odometry.PoseSinceStart();
  return 0;
}
