#pragma once
// A fake IEEE-1394 bus behind the IIDC seam: cameras with modes, rates and features, a DMA ring
// that fills in (fake) time, fault injection, and a log of every call the driver made.
#include <cstdint>
#include <deque>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "core/clock.h"
#include "drivers/iidc/iidc_bus.h"
#include "drivers/iidc/iidc_camera.h"
#include "support/stepping_clock.h"

namespace robotd::drivers::fakes {

struct FakeIidcCameraSpec {
  IidcCameraId id{0x0800460200060121ULL, 0};
  std::string vendor = "SONY";
  std::string model = "DFW-VL500 2.30";
  bool b_mode = false;
  std::map<IidcVideoMode, std::vector<IidcFramerate>> modes = {
      {IidcVideoMode::k640x480Yuv422,
       {IidcFramerate::k3_75, IidcFramerate::k7_5, IidcFramerate::k15, IidcFramerate::k30}},
      {IidcVideoMode::k320x240Yuv422, {IidcFramerate::k15, IidcFramerate::k30}},
      {IidcVideoMode::k640x480Mono8, {IidcFramerate::k15, IidcFramerate::k30}},
  };
  std::vector<IidcFeatureInfo> features;  // filled with a DFW-VL500-like set by DfwVl500()
};
// An available feature with a range and modes; its value starts at `min`.
IidcFeatureInfo FakeFeature(IidcFeature id, uint32_t min, uint32_t max, std::vector<IidcFeatureMode> modes);
FakeIidcCameraSpec DfwVl500();

class FakeIidcWorld {
 public:
  static constexpr uint64_t kUnixEpochUs = 1'700'000'000'000'000ULL;  // Unix µs at clock 0

  explicit FakeIidcWorld(std::vector<FakeIidcCameraSpec> cameras = {DfwVl500()});

  std::shared_ptr<test_support::SteppingClock> clock() const { return clock_; }
  IidcCamera::BusFactory BusFactory();  // defined in the .cc (needs the camera header)

  // The camera streams by itself at this rate once transmission is on (0 = only Deliver()).
  void SetAutoRate(double hz);
  // Puts `count` frames in the ring, the last one stamped now and earlier ones one period apart.
  void Deliver(int count, double period_s = 1.0 / 30);
  // Faults.
  void FailNextCaptureSetups(int count);  // DC1394_NO_BANDWIDTH
  void Unplug();                          // camera vanishes: calls fail, enumeration is empty
  void Replug();
  void MarkNextFrameCorrupt();
  void FailBusCreation(bool fail);     // dc1394_new fails
  void SetWrongFrameSize(bool wrong);  // frames shorter than the mode says

  std::vector<std::string> Calls() const;
  bool Called(const std::string& call) const;
  int CountCalls(const std::string& prefix) const;
  int LentFrames() const;  // dequeued and not yet enqueued
  int QueuedFrames() const;
  bool Transmitting() const;
  bool CaptureRunning() const;
  int buses_created() const;

  // --- used by the fake bus/device ---
  std::mutex& mutex() const { return mutex_; }
  void LogLocked(std::string call) { calls_.push_back(std::move(call)); }
  void ThrowIfGoneLocked(const char* call) const;
  void PushFrameLocked(uint64_t timestamp_us);

  std::vector<FakeIidcCameraSpec> cameras_;
  bool unplugged_ = false;
  bool fail_bus_ = false;
  int buses_created_ = 0;
  int capture_setup_failures_ = 0;
  bool corrupt_next_ = false;
  bool wrong_size_ = false;
  bool capture_ = false;
  bool transmitting_ = false;
  int dma_buffers_ = 0;
  IidcVideoMode mode_ = IidcVideoMode::k640x480Yuv422;
  double auto_rate_hz_ = 0;
  Seconds next_auto_frame_{0};
  uint64_t frames_made_ = 0;
  struct RingFrame {
    std::vector<uint8_t> bytes;
    uint64_t timestamp_us = 0;
    bool corrupt = false;
  };
  std::deque<RingFrame> queued_;
  std::map<uintptr_t, RingFrame> lent_;
  uintptr_t next_handle_ = 1;

 private:
  mutable std::mutex mutex_;
  std::shared_ptr<test_support::SteppingClock> clock_ = std::make_shared<test_support::SteppingClock>();
  std::vector<std::string> calls_;
  friend class FakeIidcDevice;
};

// The gray level (Y) of the n-th frame the fake camera makes (n from 0), so tests can tell frames apart.
uint8_t FakeFrameLuma(uint64_t n);

}  // namespace robotd::drivers::fakes
