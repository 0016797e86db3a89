#include "drivers/iidc/iidc_camera.h"

#include <algorithm>
#include <cmath>

#include "core/logging.h"

namespace robotd::drivers {
namespace {

constexpr uint32_t kMaxFeatureValue = 0xFFF;  // IIDC feature value fields are 12 bits

template <typename T, typename Name>
std::string JoinNames(const std::vector<T>& items, Name name) {
  std::string text;
  for (const T& item : items) text += (text.empty() ? "" : ", ") + name(item);
  return text.empty() ? "none" : text;
}

std::string ControlName(IidcControl control) {
  switch (control) {
    case IidcControl::kManual: return "manual";
    case IidcControl::kAuto: return "auto";
    case IidcControl::kOnePush: return "one_push";
    case IidcControl::kOff: return "off";
  }
  return "unknown";
}

std::optional<uint64_t> ParseGuid(std::string text) {
  if (text.rfind("0x", 0) == 0 || text.rfind("0X", 0) == 0) text = text.substr(2);
  if (text.empty() || text.size() > 16) return std::nullopt;
  uint64_t guid = 0;
  for (char c : text) {
    int digit = -1;
    if (c >= '0' && c <= '9') digit = c - '0';
    if (c >= 'a' && c <= 'f') digit = c - 'a' + 10;
    if (c >= 'A' && c <= 'F') digit = c - 'A' + 10;
    if (digit < 0) return std::nullopt;
    guid = guid << 4 | static_cast<uint64_t>(digit);
  }
  return guid;
}

std::string FormatNumber(double value) {
  char text[32];
  std::snprintf(text, sizeof text, "%g", value);
  return text;
}

}  // namespace

IidcCameraOptions ReadIidcCameraOptions(ConfigSection section) {
  IidcCameraOptions options;
  if (section.Has("guid")) {
    options.guid = ParseGuid(section.String("guid", ""));
    if (!options.guid) section.Fail("guid", "must be up to 16 hex digits, e.g. \"0800460200060121\"");
  }
  std::vector<std::string> convertible;
  for (const auto& d : IidcModes()) {
    if (d.layout) convertible.push_back(d.name);
  }
  options.video_mode = *IidcModeByName(section.Choice("video_mode", Describe(options.video_mode).name, convertible));
  const double rate_hz = section.Number("rate_hz", FramerateHz(options.framerate), 1.875, 240);
  const auto rate = FramerateFromHz(rate_hz);
  if (!rate) {
    section.Fail("rate_hz", "IIDC rates are " + JoinNames(AllFramerates(), FramerateName) + " frames/s");
  }
  options.framerate = *rate;
  options.iso_speed_mbps = static_cast<int>(section.Integer("iso_speed", options.iso_speed_mbps, 100, 3200));
  static const std::vector<int> kIsoSpeeds = {100, 200, 400, 800, 1600, 3200};
  if (std::find(kIsoSpeeds.begin(), kIsoSpeeds.end(), options.iso_speed_mbps) == kIsoSpeeds.end()) {
    section.Fail("iso_speed", "must be 100, 200, 400, 800, 1600 or 3200 (Mbit/s)");
  }
  options.dma_buffers = static_cast<int>(section.Integer("dma_buffers", options.dma_buffers, 2, 64));
  options.color = section.Choice("color", "bgr", {"bgr", "gray"}) == "gray" ? OutputColor::kGray : OutputColor::kBgr;
  options.yuv_range = section.Choice("yuv_range", "full", {"full", "video"}) == "video" ? YuvRange::kVideo : YuvRange::kFull;
  options.reset_camera_on_open = section.Bool("reset_camera_on_open", options.reset_camera_on_open);
  options.allow_bus_reset = section.Bool("allow_bus_reset", options.allow_bus_reset);
  options.stall_timeout = Seconds(section.Number("stall_timeout_s", options.stall_timeout.count(), 0.1, 60));
  options.reconnect_interval =
      Seconds(section.Number("reconnect_interval_s", options.reconnect_interval.count(), 0.1, 60));
  options.timestamp_offset = Seconds(section.Number("timestamp_offset_s", options.timestamp_offset.count(), -1, 1));

  ConfigSection features = section.Section("features");
  for (IidcFeature feature : AllFeatures()) {
    const std::string name = FeatureName(feature);
    if (!features.Has(name)) continue;
    ConfigSection table = features.Section(name);
    IidcFeatureSetting setting;
    setting.feature = feature;
    const std::string control = table.Choice("control", "manual", {"manual", "auto", "one_push", "off"});
    setting.control = control == "auto"       ? IidcControl::kAuto
                      : control == "one_push" ? IidcControl::kOnePush
                      : control == "off"      ? IidcControl::kOff
                                              : IidcControl::kManual;
    if (table.Has("value")) setting.value = static_cast<uint32_t>(table.Integer("value", 0, 0, kMaxFeatureValue));
    if (table.Has("absolute")) setting.absolute = table.Number("absolute", 0, -1e9, 1e9);
    if (table.Has("bu")) setting.bu = static_cast<uint32_t>(table.Integer("bu", 0, 0, kMaxFeatureValue));
    if (table.Has("rv")) setting.rv = static_cast<uint32_t>(table.Integer("rv", 0, 0, kMaxFeatureValue));
    const bool any_value = setting.value || setting.absolute || setting.bu || setting.rv;
    if (setting.control != IidcControl::kManual) {
      if (any_value) table.Fail("control", "a value is only used with control = \"manual\"");
    } else if (feature == IidcFeature::kWhiteBalance) {
      if (!setting.bu || !setting.rv || setting.value || setting.absolute) {
        table.Fail(setting.bu ? "rv" : "bu", "manual white balance takes `bu` and `rv` (and nothing else)");
      }
    } else {
      if (setting.bu || setting.rv) table.Fail(setting.bu ? "bu" : "rv", "only white_balance takes bu/rv");
      if (setting.value.has_value() == setting.absolute.has_value()) {
        table.Fail("value", "manual control takes exactly one of `value` (raw) or `absolute`");
      }
    }
    options.features.push_back(setting);
  }
  return options;
}

IidcCamera::IidcCamera(IidcCameraOptions options, BusFactory bus_factory, std::shared_ptr<Clock> clock)
    : options_(std::move(options)),
      bus_factory_(std::move(bus_factory)),
      clock_(std::move(clock)),
      features_(options_.features) {
  const IidcModeDescription& mode = Describe(options_.video_mode);
  info_.width_px = mode.width_px;
  info_.height_px = mode.height_px;
  info_.rate_hz = FramerateHz(options_.framerate);
}

IidcCamera::~IidcCamera() { Close(); }

void IidcCamera::Open() {
  std::lock_guard lock(device_mutex_);
  wanted_open_ = true;
  if (device_) return;
  try {
    Connect();
  } catch (const DriverError& e) {
    // Grab keeps trying to reconnect, so a daemon that starts before the camera is plugged in
    // picks it up later.
    std::lock_guard status(status_mutex_);
    health_.connected = false;
    health_.last_error = e.what();
    ++health_.errors;
    throw;
  }
}

void IidcCamera::Close() {
  std::lock_guard lock(device_mutex_);
  wanted_open_ = false;
  Disconnect();
  bus_.reset();
  std::lock_guard status(status_mutex_);
  health_.connected = false;
}

void IidcCamera::Connect() {
  last_attempt_ = clock_->Now();
  try {
    if (!bus_) bus_ = bus_factory_();
    const std::vector<IidcCameraId> ids = bus_->Enumerate();
    if (ids.empty()) throw DriverError("iidc", "no IIDC camera on the IEEE-1394 bus");
    auto chosen = ids.begin();
    if (options_.guid) {
      chosen = std::find_if(ids.begin(), ids.end(), [&](const IidcCameraId& id) { return id.guid == *options_.guid; });
      if (chosen == ids.end()) {
        throw DriverError("iidc", "no camera with GUID " + GuidText(*options_.guid) + "; found " +
                                      JoinNames(ids, [](const IidcCameraId& id) { return GuidText(id.guid); }));
      }
    }
    device_ = bus_->Open(*chosen);
    Configure();
    StartCapture();
  } catch (const DriverError&) {
    Disconnect();
    bus_.reset();
    throw;
  }
  first_frame_ = true;
  last_frame_time_ = clock_->Now();
  Logger("iidc")->info("{} {} (GUID {}): {} at {} frames/s, S{}", device_->Vendor(), device_->Model(),
                       GuidText(device_->Id().guid), Describe(options_.video_mode).name,
                       FramerateName(options_.framerate), options_.iso_speed_mbps);
  std::lock_guard status(status_mutex_);
  if (ever_connected_) ++health_.reconnects;
  ever_connected_ = true;
  health_.connected = true;
  health_.last_error.clear();
}

namespace {

const IidcFeatureInfo* FindAvailable(const std::vector<IidcFeatureInfo>& features, IidcFeature id) {
  for (const IidcFeatureInfo& f : features) {
    if (f.id == id && f.available) return &f;
  }
  return nullptr;
}

// Throws unless the camera offers what `setting` asks, so that nothing is half applied.
void Validate(const IidcFeatureSetting& setting, const std::vector<IidcFeatureInfo>& features,
              const std::string& model) {
  const std::string name = FeatureName(setting.feature);
  const IidcFeatureInfo* info = FindAvailable(features, setting.feature);
  if (info == nullptr) {
    std::vector<IidcFeature> available;
    for (const auto& f : features) {
      if (f.available) available.push_back(f.id);
    }
    throw DriverError("iidc", "feature " + name + " is not available on " + model +
                                  "; available: " + JoinNames(available, FeatureName));
  }
  auto offers = [&](IidcFeatureMode mode) {
    return std::find(info->modes.begin(), info->modes.end(), mode) != info->modes.end();
  };
  const std::string modes = JoinNames(info->modes, FeatureModeName);
  switch (setting.control) {
    case IidcControl::kOff:
      if (!info->on_off_capable) throw DriverError("iidc", "feature " + name + " cannot be switched off");
      return;
    case IidcControl::kAuto:
      if (!offers(IidcFeatureMode::kAuto)) throw DriverError("iidc", name + " has no auto mode; modes: " + modes);
      return;
    case IidcControl::kOnePush:
      if (!offers(IidcFeatureMode::kOnePushAuto)) {
        throw DriverError("iidc", name + " has no one_push mode; modes: " + modes);
      }
      return;
    case IidcControl::kManual: break;
  }
  // Cameras that list no modes still take values.
  if (!info->modes.empty() && !offers(IidcFeatureMode::kManual)) {
    throw DriverError("iidc", name + " has no manual mode; modes: " + modes);
  }
  const std::string range = "[" + std::to_string(info->min) + ", " + std::to_string(info->max) + "]";
  auto check = [&](const char* what, uint32_t value) {
    if (value < info->min || value > info->max) {
      throw DriverError("iidc", name + " " + what + " " + std::to_string(value) + " is outside the camera's range " + range);
    }
  };
  if (setting.feature == IidcFeature::kWhiteBalance && setting.bu && setting.rv) {
    check("bu", *setting.bu);
    check("rv", *setting.rv);
  } else if (setting.absolute) {
    if (!info->absolute_capable) throw DriverError("iidc", name + " has no absolute control; give a raw `value`");
    if (*setting.absolute < info->absolute_min || *setting.absolute > info->absolute_max) {
      throw DriverError("iidc", name + " absolute " + FormatNumber(*setting.absolute) + " is outside the camera's range [" +
                                    FormatNumber(info->absolute_min) + ", " + FormatNumber(info->absolute_max) + "]");
    }
  } else if (setting.value) {
    check("value", *setting.value);
  } else {
    throw DriverError("iidc", name + ": manual control needs a value");
  }
}

}  // namespace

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
    throw DriverError("iidc", FramerateName(options_.framerate) + " frames/s is not supported by " + model + " in " +
                                  mode.name + "; supported: " + JoinNames(rates, FramerateName));
  }
  if (options_.iso_speed_mbps > 400 && !device_->BModeCapable()) {
    throw DriverError("iidc", "S" + std::to_string(options_.iso_speed_mbps) + " needs 1394b, which " + model +
                                  " does not offer; use iso_speed = 400");
  }
  const std::vector<IidcFeatureInfo> features = device_->Features();
  for (const IidcFeatureSetting& setting : features_) Validate(setting, features, model);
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
  const IidcFeatureInfo* info = FindAvailable(features, setting.feature);
  if (info == nullptr) return;  // Validate ran first
  if (setting.control == IidcControl::kOff) {
    device_->SetFeaturePower(setting.feature, false);
    return;
  }
  if (info->on_off_capable) device_->SetFeaturePower(setting.feature, true);
  switch (setting.control) {
    case IidcControl::kAuto: device_->SetFeatureMode(setting.feature, IidcFeatureMode::kAuto); return;
    case IidcControl::kOnePush: device_->SetFeatureMode(setting.feature, IidcFeatureMode::kOnePushAuto); return;
    default: break;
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
        throw DriverError("iidc", std::string("capture setup failed after releasing ISO resources (") + second.what() +
                                      "); allow_bus_reset is off");
      }
      log->warn("capture setup failed again ({}); resetting the IEEE-1394 bus", second.what());
      device_->ResetBus();
      clock_->SleepFor(options_.bus_reset_settle);
      Configure();
      try {
        device_->CaptureSetup(options_.dma_buffers);
      } catch (const IidcError& third) {
        throw DriverError("iidc", std::string("capture setup failed after releasing ISO resources and a bus reset: ") +
                                      third.what());
      }
    }
  }
  try {
    device_->SetTransmission(true);
  } catch (const IidcError&) {
    try {
      device_->CaptureStop();
    } catch (const IidcError&) {
    }
    throw;
  }
}

void IidcCamera::Disconnect() {
  if (!device_) return;
  // Best effort: the camera may be gone already.
  try {
    device_->SetTransmission(false);
  } catch (const IidcError&) {
  }
  try {
    device_->CaptureStop();
  } catch (const IidcError&) {
  }
  try {
    device_->ReleaseAllIso();
  } catch (const IidcError&) {
  }
  device_.reset();
}

void IidcCamera::Fail(const std::string& what) {
  Disconnect();
  bus_.reset();
  last_attempt_ = clock_->Now();
  Logger("iidc")->error("camera lost: {}; reconnecting every {} s", what, options_.reconnect_interval.count());
  {
    std::lock_guard status(status_mutex_);
    health_.connected = false;
    health_.last_error = what;
    ++health_.errors;
  }
  throw DriverError("iidc", what);
}

std::optional<Frame> IidcCamera::Grab(Seconds timeout) {
  std::lock_guard lock(device_mutex_);
  if (!wanted_open_) throw DriverError("iidc", "not open");
  if (!device_) return GrabDisconnected(timeout);
  return GrabStreaming(timeout);
}

std::optional<Frame> IidcCamera::GrabDisconnected(Seconds timeout) {
  const Seconds deadline = clock_->Now() + timeout;
  while (true) {
    const Seconds now = clock_->Now();
    if (now - last_attempt_ >= options_.reconnect_interval) {
      try {
        Connect();
        Logger("iidc")->info("camera reconnected");
        return GrabStreaming(deadline - clock_->Now());
      } catch (const DriverError& e) {
        // Reported once when the camera was lost; retries only go to the debug log.
        Logger("iidc")->debug("reconnect failed: {}", e.what());
        std::lock_guard status(status_mutex_);
        health_.last_error = e.what();
      }
    }
    if (clock_->Now() >= deadline) return std::nullopt;
    clock_->SleepFor(std::min(deadline, last_attempt_ + options_.reconnect_interval) - clock_->Now());
  }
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
  const double age_s = unix_now > raw.timestamp_us ? static_cast<double>(unix_now - raw.timestamp_us) * 1e-6 : 0.0;
  frame.timestamp = now - Seconds(age_s) + options_.timestamp_offset;
  // Frames the ring overwrote while nobody grabbed show as a gap in the driver's timestamps.
  uint64_t produced = drained + 1;
  if (!first_frame_ && raw.timestamp_us > last_timestamp_us_) {
    const double periods = static_cast<double>(raw.timestamp_us - last_timestamp_us_) * 1e-6 *
                           FramerateHz(options_.framerate);
    produced = std::max<uint64_t>(produced, static_cast<uint64_t>(std::llround(periods)));
  }
  sequence_ += produced;
  frame.sequence = sequence_;
  first_frame_ = false;
  last_timestamp_us_ = raw.timestamp_us;
  last_frame_time_ = now;
  std::lock_guard status(status_mutex_);
  frames_drained_ += drained;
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
    Validate(setting, features, device_->Model());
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

std::vector<IidcFeatureInfo> IidcCamera::Features() const {
  std::lock_guard status(status_mutex_);
  return feature_info_;
}

uint64_t IidcCamera::FramesDrained() const {
  std::lock_guard status(status_mutex_);
  return frames_drained_;
}

CameraInfo IidcCamera::Info() const {
  std::lock_guard status(status_mutex_);
  return info_;
}

DeviceHealth IidcCamera::Health() const {
  std::lock_guard status(status_mutex_);
  return health_;
}

}  // namespace robotd::drivers
