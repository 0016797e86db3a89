#include "tests/drivers/support/iidc_fake_bus.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "core/locked_copy.h"

namespace robotd::drivers::fakes {

IidcFeatureInfo FakeFeature(IidcFeature id, uint32_t min, uint32_t max, std::vector<IidcFeatureMode> modes) {
  IidcFeatureInfo info;
  info.id = id;
  info.available = true;
  info.min = min;
  info.max = max;
  info.value = min;
  info.modes = std::move(modes);
  return info;
}

FakeIidcCameraSpec DfwVl500() {
  FakeIidcCameraSpec spec;
  auto feature = FakeFeature;
  using M = IidcFeatureMode;
  spec.features = {
      feature(IidcFeature::kBrightness, 0, 127, {M::kManual}),
      feature(IidcFeature::kWhiteBalance, 0, 255, {M::kManual, M::kAuto, M::kOnePushAuto}),
      feature(IidcFeature::kShutter, 0, 2047, {M::kManual, M::kAuto}),
      feature(IidcFeature::kGain, 0, 18, {M::kManual, M::kAuto}),
      feature(IidcFeature::kIris, 0, 15, {M::kManual, M::kAuto}),
      feature(IidcFeature::kFocus, 0, 1023, {M::kManual, M::kAuto, M::kOnePushAuto}),
      feature(IidcFeature::kZoom, 40, 1432, {M::kManual}),
      feature(IidcFeature::kPan, 0, 0, {}),
  };
  spec.features.back().available = false;    // listed by the camera but absent
  spec.features[3].absolute_capable = true;  // gain in dB
  spec.features[3].absolute_min = 0;
  spec.features[3].absolute_max = 18;
  spec.features[4].on_off_capable = true;  // iris
  return spec;
}

uint8_t FakeFrameLuma(uint64_t n) { return static_cast<uint8_t>(16 + (n * 7) % 220); }

FakeIidcWorld::FakeIidcWorld(std::vector<FakeIidcCameraSpec> cameras) : cameras_(std::move(cameras)) {}

void FakeIidcWorld::SetAutoRate(double hz) {
  std::lock_guard lock(mutex_);
  auto_rate_hz_ = hz;
  next_auto_frame_ = clock_->Now() + Seconds(1.0 / hz);
}

void FakeIidcWorld::Deliver(int count, double period_s) {
  std::lock_guard lock(mutex_);
  const uint64_t now_us = kUnixEpochUs + static_cast<uint64_t>(std::llround(clock_->Now().count() * 1e6));
  for (int i = count - 1; i >= 0; --i)
    PushFrameLocked(now_us - static_cast<uint64_t>(std::llround(i * period_s * 1e6)));
}

void FakeIidcWorld::PushFrameLocked(uint64_t timestamp_us) {
  const uint64_t n = frames_made_++;
  if (!capture_ || !transmitting_) return;
  // A full ring drops new frames: the DMA has nowhere to put them.
  if (static_cast<int>(queued_.size() + lent_.size()) >= dma_buffers_) return;
  const IidcModeDescription& d = Describe(mode_);
  RingFrame frame;
  const size_t bytes = PackedLineBytes(*d.layout, d.width_px) * static_cast<size_t>(d.height_px);
  frame.bytes.assign(wrong_size_ ? bytes / 2 : bytes, FakeFrameLuma(n));
  if (*d.layout == PixelLayout::kUyvy) {
    for (size_t i = 0; i < frame.bytes.size(); i += 2) frame.bytes[i] = 128;  // U and V
  }
  frame.timestamp_us = timestamp_us;
  frame.corrupt = corrupt_next_;
  corrupt_next_ = false;
  queued_.push_back(std::move(frame));
}

void FakeIidcWorld::FailNextCaptureSetups(int count) {
  std::lock_guard lock(mutex_);
  capture_setup_failures_ = count;
}
void FakeIidcWorld::Unplug() {
  std::lock_guard lock(mutex_);
  unplugged_ = true;
  queued_.clear();
  capture_ = false;
  transmitting_ = false;
}
void FakeIidcWorld::Replug() {
  std::lock_guard lock(mutex_);
  unplugged_ = false;
}
void FakeIidcWorld::MarkNextFrameCorrupt() {
  std::lock_guard lock(mutex_);
  corrupt_next_ = true;
}
void FakeIidcWorld::FailBusCreation(bool fail) {
  std::lock_guard lock(mutex_);
  fail_bus_ = fail;
}
void FakeIidcWorld::SetWrongFrameSize(bool wrong) {
  std::lock_guard lock(mutex_);
  wrong_size_ = wrong;
}

std::vector<std::string> FakeIidcWorld::Calls() const { return LockedCopy(mutex_, calls_); }
bool FakeIidcWorld::Called(const std::string& call) const {
  std::lock_guard lock(mutex_);
  return std::find(calls_.begin(), calls_.end(), call) != calls_.end();
}
int FakeIidcWorld::CountCalls(const std::string& prefix) const {
  std::lock_guard lock(mutex_);
  return static_cast<int>(std::count_if(calls_.begin(), calls_.end(),
                                        [&](const std::string& c) { return c.rfind(prefix, 0) == 0; }));
}
int FakeIidcWorld::LentFrames() const {
  return UnderLock(mutex_, [&] { return static_cast<int>(lent_.size()); });
}
int FakeIidcWorld::QueuedFrames() const {
  return UnderLock(mutex_, [&] { return static_cast<int>(queued_.size()); });
}
bool FakeIidcWorld::Transmitting() const { return LockedCopy(mutex_, transmitting_); }
bool FakeIidcWorld::CaptureRunning() const { return LockedCopy(mutex_, capture_); }
int FakeIidcWorld::buses_created() const { return LockedCopy(mutex_, buses_created_); }

void FakeIidcWorld::ThrowIfGoneLocked(const char* call) const {
  if (unplugged_) throw IidcError(call, -9, "Generic IOCTL failure");  // DC1394_IOCTL_FAILURE
}

class FakeIidcDevice final : public IidcDevice {
 public:
  FakeIidcDevice(FakeIidcWorld* world, size_t index) : world_(world), index_(index) {}
  ~FakeIidcDevice() override {
    std::lock_guard lock(world_->mutex());
    world_->LogLocked("camera_free");
  }

  IidcCameraId Id() const override { return Spec().id; }
  std::string Vendor() const override { return Spec().vendor; }
  std::string Model() const override { return Spec().model; }
  bool BModeCapable() const override { return Spec().b_mode; }

  std::vector<IidcVideoMode> SupportedModes() override {
    auto lock = Enter("get_supported_modes");
    std::vector<IidcVideoMode> modes;
    for (const auto& [mode, rates] : Spec().modes) modes.push_back(mode);
    return modes;
  }
  std::vector<IidcFramerate> SupportedFramerates(IidcVideoMode mode) override {
    auto lock = Enter("get_supported_framerates");
    auto it = Spec().modes.find(mode);
    return it == Spec().modes.end() ? std::vector<IidcFramerate>{} : it->second;
  }
  std::vector<IidcFeatureInfo> Features() override {
    auto lock = Enter("feature_get_all");
    return Spec().features;
  }
  void ResetCamera() override { auto lock = Enter("camera_reset"); }
  void SetOperationMode1394b(bool b) override {
    auto lock = Enter(b ? "operation_mode 1394b" : "operation_mode legacy");
  }
  void SetIsoSpeed(int mbps) override { auto lock = Enter("iso_speed " + std::to_string(mbps)); }
  void SetVideoMode(IidcVideoMode mode) override {
    auto lock = Enter("video_mode " + Describe(mode).name);
    world_->mode_ = mode;
  }
  void SetFramerate(IidcFramerate rate) override { auto lock = Enter("framerate " + FramerateName(rate)); }
  void SetFeaturePower(IidcFeature f, bool on) override {
    auto lock = Enter("feature_power " + FeatureName(f) + (on ? " on" : " off"));
  }
  void SetFeatureMode(IidcFeature f, IidcFeatureMode mode) override {
    auto lock = Enter("feature_mode " + FeatureName(f) + " " + FeatureModeName(mode));
  }
  void SetFeatureValue(IidcFeature f, uint32_t value) override {
    auto lock = Enter("feature_value " + FeatureName(f) + " " + std::to_string(value));
  }
  void SetWhiteBalance(uint32_t bu, uint32_t rv) override {
    auto lock = Enter("white_balance " + std::to_string(bu) + " " + std::to_string(rv));
  }
  void SetAbsoluteControl(IidcFeature f, bool on) override {
    auto lock = Enter("absolute_control " + FeatureName(f) + (on ? " on" : " off"));
  }
  void SetAbsoluteValue(IidcFeature f, double value) override {
    char text[32];
    std::snprintf(text, sizeof text, "%g", value);
    auto lock = Enter("absolute_value " + FeatureName(f) + " " + text);
  }

  void CaptureSetup(int dma_buffers) override {
    auto lock = Enter("capture_setup " + std::to_string(dma_buffers));
    if (world_->capture_setup_failures_ > 0) {
      --world_->capture_setup_failures_;
      throw IidcError("dc1394_capture_setup", -8, "No iso bandwidth");  // DC1394_NO_BANDWIDTH
    }
    EXPECT_FALSE(world_->capture_) << "capture set up twice";
    world_->capture_ = true;
    world_->dma_buffers_ = dma_buffers;
  }
  void CaptureStop() override {
    auto lock = Enter("capture_stop");
    if (!world_->capture_) throw IidcError("dc1394_capture_stop", -10, "Capture is not set");
    world_->capture_ = false;
    world_->queued_.clear();
    EXPECT_TRUE(world_->lent_.empty()) << "capture stopped with frames still lent";
  }
  void SetTransmission(bool on) override {
    auto lock = Enter(on ? "transmission on" : "transmission off");
    world_->transmitting_ = on;
    if (on)
      world_->next_auto_frame_ =
          world_->clock()->Now() + Seconds(world_->auto_rate_hz_ > 0 ? 1.0 / world_->auto_rate_hz_ : 0);
  }
  uint32_t IsoChannel() override {
    auto lock = Enter("get_iso_channel");
    return 3;
  }
  uint32_t BandwidthUsage() override {
    auto lock = Enter("get_bandwidth_usage");
    return 1234;
  }
  void ReleaseAllIso() override { auto lock = Enter("iso_release_all"); }
  void ReleaseIsoChannel(uint32_t channel) override {
    auto lock = Enter("iso_release_channel " + std::to_string(channel));
  }
  void ReleaseIsoBandwidth(uint32_t units) override {
    auto lock = Enter("iso_release_bandwidth " + std::to_string(units));
  }
  void ResetBus() override { auto lock = Enter("reset_bus"); }

  bool WaitForFrame(Seconds timeout) override {
    std::lock_guard lock(world_->mutex());
    world_->ThrowIfGoneLocked("poll");
    EXPECT_TRUE(world_->capture_) << "waiting without capture";
    if (!world_->queued_.empty()) return true;
    const Seconds now = world_->clock()->Now();
    if (world_->auto_rate_hz_ > 0 && world_->transmitting_ && world_->next_auto_frame_ - now <= timeout) {
      world_->clock()->SleepFor(world_->next_auto_frame_ - now);
      world_->PushFrameLocked(FakeIidcWorld::kUnixEpochUs +
                              static_cast<uint64_t>(std::llround(world_->next_auto_frame_.count() * 1e6)));
      world_->next_auto_frame_ += Seconds(1.0 / world_->auto_rate_hz_);
      return !world_->queued_.empty();
    }
    world_->clock()->SleepFor(timeout);
    return false;
  }

  std::optional<IidcRawFrame> DequeuePoll() override {
    std::lock_guard lock(world_->mutex());
    world_->ThrowIfGoneLocked("dc1394_capture_dequeue");
    EXPECT_TRUE(world_->capture_) << "dequeue without capture";
    if (world_->queued_.empty()) return std::nullopt;
    const uintptr_t handle = world_->next_handle_++;
    auto& frame = world_->lent_[handle] = std::move(world_->queued_.front());
    world_->queued_.pop_front();
    const IidcModeDescription& d = Describe(world_->mode_);
    IidcRawFrame raw;
    raw.image = frame.bytes.data();
    raw.image_bytes = frame.bytes.size();
    raw.width_px = d.width_px;
    raw.height_px = d.height_px;
    raw.stride_bytes = PackedLineBytes(*d.layout, d.width_px);
    raw.timestamp_us = frame.timestamp_us;
    raw.frames_behind = static_cast<uint32_t>(world_->queued_.size());
    raw.corrupt = frame.corrupt;
    raw.handle = reinterpret_cast<void*>(handle);
    return raw;
  }

  void Enqueue(const IidcRawFrame& frame) override {
    std::lock_guard lock(world_->mutex());
    const auto handle = reinterpret_cast<uintptr_t>(frame.handle);
    EXPECT_EQ(world_->lent_.erase(handle), 1u) << "enqueue of a frame that was not lent";
    world_->ThrowIfGoneLocked("dc1394_capture_enqueue");
  }

  uint64_t UnixTimeMicros() const override {
    return FakeIidcWorld::kUnixEpochUs +
           static_cast<uint64_t>(std::llround(world_->clock()->Now().count() * 1e6));
  }

 private:
  const FakeIidcCameraSpec& Spec() const { return world_->cameras_[index_]; }
  std::unique_lock<std::mutex> Enter(std::string call) {
    std::unique_lock lock(world_->mutex());
    world_->LogLocked(call);
    world_->ThrowIfGoneLocked(call.c_str());
    return lock;
  }

  FakeIidcWorld* world_;
  size_t index_;
};

class FakeIidcBus final : public IidcBus {
 public:
  explicit FakeIidcBus(FakeIidcWorld* world) : world_(world) {}
  std::vector<IidcCameraId> Enumerate() override {
    std::lock_guard lock(world_->mutex());
    world_->LogLocked("enumerate");
    std::vector<IidcCameraId> ids;
    if (world_->unplugged_) return ids;
    for (const auto& camera : world_->cameras_) ids.push_back(camera.id);
    return ids;
  }
  std::unique_ptr<IidcDevice> Open(const IidcCameraId& id) override {
    std::lock_guard lock(world_->mutex());
    world_->LogLocked("camera_new " + GuidText(id.guid));
    for (size_t i = 0; i < world_->cameras_.size(); ++i) {
      if (world_->cameras_[i].id.guid == id.guid) return std::make_unique<FakeIidcDevice>(world_, i);
    }
    throw IidcError("dc1394_camera_new_unit", -4, "no such camera");
  }

 private:
  FakeIidcWorld* world_;
};

IidcCamera::BusFactory FakeIidcWorld::BusFactory() {
  return [this]() -> std::unique_ptr<IidcBus> {
    std::lock_guard lock(mutex_);
    if (fail_bus_) throw DriverError("iidc", "dc1394_new failed");
    ++buses_created_;
    return std::make_unique<FakeIidcBus>(this);
  };
}

}  // namespace robotd::drivers::fakes
