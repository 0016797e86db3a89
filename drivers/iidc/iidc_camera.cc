#include "drivers/iidc/iidc_camera.h"

#include <algorithm>
#include <cmath>

#include "core/locked_copy.h"
#include "core/logging.h"
#include "drivers/iidc/internal/text.h"

namespace robotd::drivers {

using iidc_internal::FormatNumber;
using iidc_internal::JoinNames;

namespace iidc_camera {

// Cleaning up after a camera that may be gone already: its errors change nothing.
template <typename Call>
void BestEffort(Call call) {
  try {
    call();
  } catch (const IidcError&) {
  }
}

}  // namespace iidc_camera

using iidc_camera::BestEffort;

IidcCamera::IidcCamera(IidcCameraOptions options, BusFactory bus_factory, std::shared_ptr<Clock> clock)
    : Camera("iidc"),
      options_(std::move(options)),
      bus_factory_(std::move(bus_factory)),
      clock_(std::move(clock)),
      features_(options_.features),
      link_("iidc", options_.reconnect_interval, clock_,
            {[this] { ConnectDevice(); }, [this] { DisconnectDevice(); }}) {
  options_.Check();
  const IidcModeDescription& mode = Describe(options_.video_mode);
  info_.width_px = mode.width_px;
  info_.height_px = mode.height_px;
  info_.rate_hz = FramerateHz(options_.framerate);
}

IidcCamera::~IidcCamera() { Close(); }

void IidcCamera::Open() {
  std::lock_guard lock(device_mutex_);
  link_.MarkOpen();
  if (device_) return;
  // On failure Grab keeps trying to reconnect, so a daemon that starts before the camera is
  // plugged in picks it up later.
  link_.Connect();
}

void IidcCamera::Close() {
  std::lock_guard lock(device_mutex_);
  link_.MarkClosed();
  link_.Disconnect();
}

void IidcCamera::DisconnectDevice() {
  Disconnect();
  bus_.reset();
}

void IidcCamera::ConnectDevice() {
  if (!bus_) bus_ = bus_factory_();
  const std::vector<IidcCameraId> ids = bus_->Enumerate();
  if (ids.empty()) throw DriverError("iidc", "no IIDC camera on the IEEE-1394 bus");
  auto chosen = ids.begin();
  if (options_.guid) {
    chosen = std::find_if(ids.begin(), ids.end(),
                          [&](const IidcCameraId& id) { return id.guid == *options_.guid; });
    if (chosen == ids.end()) {
      throw DriverError("iidc", "no camera with GUID " + GuidText(*options_.guid) + "; found " +
                                    JoinNames(ids, [](const IidcCameraId& id) { return GuidText(id.guid); }));
    }
  }
  device_ = bus_->Open(*chosen);
  Configure();
  StartCapture();
  sequence_.Restart();
  last_frame_time_ = clock_->Now();
  Logger("iidc")->info("{} {} (GUID {}): {} at {} frames/s, S{}", device_->Vendor(), device_->Model(),
                       GuidText(device_->Id().guid), Describe(options_.video_mode).name,
                       FramerateName(options_.framerate), options_.iso_speed_mbps);
}

void IidcCamera::Configure() {
  const std::string model = device_->Model();
  const IidcModeDescription& mode = Describe(options_.video_mode);
  if (!mode.layout) throw DriverError("iidc", "video mode " + mode.name + " cannot be converted to BGR/gray");
  const std::vector<IidcVideoMode> modes = device_->SupportedModes();
  if (std::find(modes.begin(), modes.end(), options_.video_mode) == modes.end()) {
    throw DriverError("iidc", "video mode " + mode.name + " is not supported by " + model + "; supported: " +
                                  JoinNames(modes, [](IidcVideoMode m) { return Describe(m).name; }));
  }
  const std::vector<IidcFramerate> rates = device_->SupportedFramerates(options_.video_mode);
  if (std::find(rates.begin(), rates.end(), options_.framerate) == rates.end()) {
    throw DriverError("iidc", FramerateName(options_.framerate) + " frames/s is not supported by " + model +
                                  " in " + mode.name + "; supported: " + JoinNames(rates, FramerateName));
  }
  if (options_.iso_speed_mbps > 400 && !device_->BModeCapable()) {
    throw DriverError("iidc", "S" + std::to_string(options_.iso_speed_mbps) + " needs 1394b, which " + model +
                                  " does not offer; use iso_speed = 400");
  }
  const std::vector<IidcFeatureInfo> features = device_->Features();
  for (const IidcFeatureSetting& setting : features_) ValidateFeatureSetting(setting, features, model);
  {
    std::lock_guard status(status_mutex_);
    feature_info_ = features;
  }

  if (options_.reset_camera_on_open) device_->ResetCamera();
  // A process that died while streaming leaves transmission on; stop it before changing modes.
  try {
    device_->SetTransmission(false);
  } catch (const IidcError& e) {
    Logger("iidc")->debug("stopping an earlier transmission: {}", e.what());
  }
  device_->SetOperationMode1394b(options_.iso_speed_mbps > 400);
  device_->SetIsoSpeed(options_.iso_speed_mbps);
  device_->SetVideoMode(options_.video_mode);
  device_->SetFramerate(options_.framerate);
  for (const IidcFeatureSetting& setting : features_) ApplyFeature(setting);
}

void IidcCamera::ApplyFeature(const IidcFeatureSetting& setting) {
  std::vector<IidcFeatureInfo> features;
  {
    std::lock_guard status(status_mutex_);
    features = feature_info_;
  }
  const IidcFeatureInfo* info = FindAvailableFeature(features, setting.feature);
  if (info == nullptr) return;  // Validate ran first
  if (setting.control == IidcControl::kOff) {
    device_->SetFeaturePower(setting.feature, false);
    return;
  }
  if (info->on_off_capable) device_->SetFeaturePower(setting.feature, true);
  switch (setting.control) {
    case IidcControl::kAuto:
      device_->SetFeatureMode(setting.feature, IidcFeatureMode::kAuto);
      return;
    case IidcControl::kOnePush:
      device_->SetFeatureMode(setting.feature, IidcFeatureMode::kOnePushAuto);
      return;
    default:
      break;
  }
  if (!info->modes.empty()) device_->SetFeatureMode(setting.feature, IidcFeatureMode::kManual);
  if (setting.absolute) {
    device_->SetAbsoluteControl(setting.feature, true);
    device_->SetAbsoluteValue(setting.feature, *setting.absolute);
    return;
  }
  if (info->absolute_capable) device_->SetAbsoluteControl(setting.feature, false);
  if (setting.feature == IidcFeature::kWhiteBalance) {
    device_->SetWhiteBalance(*setting.bu, *setting.rv);
  } else {
    device_->SetFeatureValue(setting.feature, *setting.value);
  }
}

void IidcCamera::StartCapture() {
  auto log = Logger("iidc");
  try {
    device_->CaptureSetup(options_.dma_buffers);
  } catch (const IidcError& first) {
    // Usually "no bandwidth": an earlier process (maybe this one, crashed) still holds the ISO
    // channel/bandwidth. iso_release_all only frees what this handle allocated, so release the
    // camera's channel and bandwidth explicitly too.
    log->warn("capture setup failed ({}); releasing ISO resources and retrying", first.what());
    try {
      const uint32_t channel = device_->IsoChannel();
      const uint32_t units = device_->BandwidthUsage();
      device_->ReleaseAllIso();
      device_->ReleaseIsoChannel(channel);
      device_->ReleaseIsoBandwidth(units);
    } catch (const IidcError& e) {
      log->warn("releasing ISO resources: {}", e.what());
    }
    try {
      device_->CaptureSetup(options_.dma_buffers);
    } catch (const IidcError& second) {
      if (!options_.allow_bus_reset) {
        throw DriverError("iidc", std::string("capture setup failed after releasing ISO resources (") +
                                      second.what() + "); allow_bus_reset is off");
      }
      log->warn("capture setup failed again ({}); resetting the IEEE-1394 bus", second.what());
      device_->ResetBus();
      clock_->SleepFor(options_.bus_reset_settle);
      Configure();
      try {
        device_->CaptureSetup(options_.dma_buffers);
      } catch (const IidcError& third) {
        throw DriverError(
            "iidc", std::string("capture setup failed after releasing ISO resources and a bus reset: ") +
                        third.what());
      }
    }
  }
  try {
    device_->SetTransmission(true);
  } catch (const IidcError&) {
    BestEffort([&] { device_->CaptureStop(); });
    throw;
  }
}

void IidcCamera::Disconnect() {
  if (!device_) return;
  // Best effort: the camera may be gone already.
  BestEffort([&] { device_->SetTransmission(false); });
  BestEffort([&] { device_->CaptureStop(); });
  BestEffort([&] { device_->ReleaseAllIso(); });
  device_.reset();
}

void IidcCamera::Fail(const std::string& what) {
  link_.Lost(what);
  throw DriverError("iidc", what);
}

std::optional<Frame> IidcCamera::Grab(Seconds timeout) {
  std::lock_guard lock(device_mutex_);
  if (!link_.open()) throw DriverError("iidc", "not open");
  if (!device_) return GrabDisconnected(timeout);
  return GrabStreaming(timeout);
}

std::optional<Frame> IidcCamera::GrabDisconnected(Seconds timeout) {
  const Seconds deadline = clock_->Now() + timeout;
  if (!link_.ReconnectBefore(deadline)) return std::nullopt;
  Logger("iidc")->info("camera reconnected");
  return GrabStreaming(deadline - clock_->Now());
}

std::optional<Frame> IidcCamera::GrabStreaming(Seconds timeout) {
  const Seconds deadline = clock_->Now() + timeout;
  try {
    while (true) {
      std::optional<IidcRawFrame> raw = device_->DequeuePoll();
      if (!raw) {
        const Seconds now = clock_->Now();
        if (now - last_frame_time_ > options_.stall_timeout) {
          Fail("no frame for " + FormatNumber((now - last_frame_time_).count()) + " s");
        }
        if (now >= deadline) return std::nullopt;
        device_->WaitForFrame(std::min(deadline, last_frame_time_ + options_.stall_timeout) - now +
                              Seconds(1e-3));
        continue;
      }
      // Newest-frame policy: give back every frame that has a newer one behind it.
      uint32_t drained = 0;
      while (raw->frames_behind > 0) {
        std::optional<IidcRawFrame> newer = device_->DequeuePoll();
        if (!newer) break;
        device_->Enqueue(*raw);
        raw = newer;
        ++drained;
      }
      if (raw->corrupt) {
        Logger("iidc")->debug("dropping a corrupt frame");
        device_->Enqueue(*raw);
        continue;
      }
      std::optional<Frame> frame;
      std::string conversion_error;
      try {
        frame = ToFrame(*raw, drained);
      } catch (const ImageConversionError& e) {
        conversion_error = e.what();
      }
      device_->Enqueue(*raw);
      if (!frame) Fail("frame does not match the video mode: " + conversion_error);
      return frame;
    }
  } catch (const IidcError& e) {
    Fail(e.what());
  }
}

Frame IidcCamera::ToFrame(const IidcRawFrame& raw, uint32_t drained) {
  const IidcModeDescription& mode = Describe(options_.video_mode);
  Frame frame;
  frame.image = ConvertToImage(
      RawImage{raw.image, raw.image_bytes, raw.width_px, raw.height_px, raw.stride_bytes, *mode.layout},
      options_.color, options_.yuv_range);
  // The driver stamps the frame (Unix µs) when it lands in the ring; carry its age over to our clock.
  const Seconds now = clock_->Now();
  const uint64_t unix_now = device_->UnixTimeMicros();
  const double age_s =
      unix_now > raw.timestamp_us ? static_cast<double>(unix_now - raw.timestamp_us) * 1e-6 : 0.0;
  frame.timestamp = now - Seconds(age_s) + options_.timestamp_offset;
  // Frames the ring overwrote while nobody grabbed show as a gap in the driver's timestamps.
  std::optional<uint64_t> periods;
  if (raw.timestamp_us > last_timestamp_us_) {
    periods = static_cast<uint64_t>(std::llround(static_cast<double>(raw.timestamp_us - last_timestamp_us_) *
                                                 1e-6 * FramerateHz(options_.framerate)));
  }
  frame.sequence = sequence_.Next(drained, periods);
  last_timestamp_us_ = raw.timestamp_us;
  last_frame_time_ = now;
  return frame;
}

void IidcCamera::SetFeature(const IidcFeatureSetting& setting) {
  std::lock_guard lock(device_mutex_);
  if (device_) {
    std::vector<IidcFeatureInfo> features;
    {
      std::lock_guard status(status_mutex_);
      features = feature_info_;
    }
    ValidateFeatureSetting(setting, features, device_->Model());
    try {
      ApplyFeature(setting);
    } catch (const IidcError& e) {
      throw DriverError("iidc", "setting " + FeatureName(setting.feature) + ": " + e.what());
    }
  }
  auto same = [&](const IidcFeatureSetting& s) { return s.feature == setting.feature; };
  features_.erase(std::remove_if(features_.begin(), features_.end(), same), features_.end());
  features_.push_back(setting);
  Logger("iidc")->info("{} set to {}", FeatureName(setting.feature), ControlName(setting.control));
}

std::vector<IidcFeatureInfo> IidcCamera::Features() const { return LockedCopy(status_mutex_, feature_info_); }

uint64_t IidcCamera::FramesDrained() const { return sequence_.drained(); }

CameraInfo IidcCamera::Info() const { return LockedCopy(status_mutex_, info_); }

DeviceHealth IidcCamera::Health() const { return link_.Health(); }

}  // namespace robotd::drivers
