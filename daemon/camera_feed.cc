#include "daemon/camera_feed.h"

#include <algorithm>
#include <cstdio>
#include <stdexcept>

#include "core/enum_names.h"
#include "core/logging.h"
#include "core/options_check.h"
#include "core/utc_time.h"

namespace robotd {

void CameraFeedOptions::Check() const {
  OptionsCheck("CameraFeedOptions")
      .That(grab_timeout_s > 0 && grab_timeout_s <= 2, "grab_timeout_s",
            "must be in (0, 2], got " + FormatOptionNumber(grab_timeout_s))
      .InRange("ptu_poll_period_s", ptu_poll_period_s, 0, 10)
      .InRange("stall_after_s", stall_after_s, 0.1, 60);
}

const char* CameraFeed::StateName(State state) {
  static constexpr EnumName<State> kNames[] = {{State::kStarting, "starting"},
                                               {State::kStreaming, "streaming"},
                                               {State::kStalled, "stalled"},
                                               {State::kWrongSize, "wrong_size"},
                                               {State::kDisconnected, "disconnected"}};
  return NameIn(kNames, state);
}

nlohmann::json ToJson(const CameraFeedHealth& health) {
  nlohmann::json json = {{"state", health.state},
                         {"last_error", health.last_error},
                         {"seconds_since_frame", health.seconds_since_frame},
                         {"wrong_size_frames", health.wrong_size_frames},
                         {"faults", health.faults}};
  json["frames_missing_since"] =
      health.frames_missing_since.empty() ? nlohmann::json(nullptr) : nlohmann::json(health.frames_missing_since);
  return json;
}

nlohmann::json ToJson(const CameraFeedStats& stats) {
  nlohmann::json consumers = nlohmann::json::object();
  for (const auto& consumer : stats.consumers) {
    consumers[consumer.name] = {{"delivered", consumer.delivered}, {"missed", consumer.missed}};
  }
  return {{"frames", stats.frames},
          {"camera_errors", stats.camera_errors},
          {"last_error", stats.last_error},
          {"health", ToJson(stats.health)},
          {"consumers", consumers}};
}

CameraFeed::CameraFeed(CameraFeedOptions options, drivers::Camera& camera, drivers::PanTilt* pan_tilt,
                       drivers::Base* base, drivers::Heading* heading)
    : options_((options.Check(), options)), camera_(camera), pan_tilt_(pan_tilt), base_(base), heading_(heading) {}

CameraFeed::~CameraFeed() { Stop(); }

std::shared_ptr<FrameMailbox> CameraFeed::AddConsumer(std::string name) {
  if (loop_.running()) throw std::logic_error("CameraFeed::AddConsumer after Start");
  consumers_.push_back(std::make_shared<FrameMailbox>(std::move(name)));
  return consumers_.back();
}

void CameraFeed::Start() {
  {
    std::lock_guard lock(mutex_);
    last_good_frame_ = last_any_frame_ = std::chrono::steady_clock::now();
    last_good_frame_utc_ = std::chrono::system_clock::now();
  }
  loop_.Start([this] { Step(); });
}

void CameraFeed::Stop() {
  loop_.Stop();
  for (auto& consumer : consumers_) consumer->Close();
}

CameraFeedStats CameraFeed::Stats() const {
  CameraFeedStats stats;
  {
    std::lock_guard lock(mutex_);
    stats = stats_;
    stats.health.state = StateName(state_);
    stats.health.seconds_since_frame =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - last_good_frame_).count();
    if (state_ != State::kStreaming) stats.health.frames_missing_since = UtcIso8601(last_good_frame_utc_);
  }
  for (const auto& consumer : consumers_) {
    stats.consumers.push_back({consumer->name(), consumer->delivered(), consumer->missed()});
  }
  return stats;
}

void CameraFeed::Stamp(drivers::Frame& frame) {
  auto log = Logger("camera");
  if (!frame.ptu_at_exposure && pan_tilt_ && options_.ptu_poll_period_s > 0) {
    if (frame.timestamp - last_ptu_poll_ >= Seconds(options_.ptu_poll_period_s)) {
      last_ptu_poll_ = frame.timestamp;
      try {
        last_ptu_ = pan_tilt_->Position();
      } catch (const std::exception& error) {
        last_ptu_.reset();  // a stale pose is worse than none
        log->debug("PTU position for frame {}: {}", frame.sequence, error.what());
      }
    }
    frame.ptu_at_exposure = last_ptu_;
  }
  if (base_) {
    try {
      frame.odometry_at_exposure = base_->State().odometry;
    } catch (const std::exception& error) {
      log->debug("odometry for frame {}: {}", frame.sequence, error.what());
    }
  }
  if (heading_) {
    try {
      frame.heading_at_exposure_rad = heading_->YawRad();
    } catch (const std::exception& error) {
      log->debug("heading for frame {}: {}", frame.sequence, error.what());
    }
  }
}

std::string CameraFeed::WrongSize(const drivers::Frame& frame) const {
  const drivers::CameraInfo info = camera_.Info();
  const cv::Size size = frame.image.size();
  if (frame.image.empty()) return "frame " + std::to_string(frame.sequence) + " has no image";
  if (info.width_px <= 0 || info.height_px <= 0) return "";  // nothing negotiated to compare with
  if (size.width == info.width_px && size.height == info.height_px) return "";
  return "frame " + std::to_string(frame.sequence) + " is " + std::to_string(size.width) + "x" +
         std::to_string(size.height) + ", the camera negotiated " + std::to_string(info.width_px) + "x" +
         std::to_string(info.height_px) + ": dropped";
}

void CameraFeed::CheckSilence() {
  const drivers::DeviceHealth device = camera_.Health();
  if (!device.connected) {
    connected_ = false;
    Enter(State::kDisconnected, device.last_error.empty() ? "the camera is not connected" : device.last_error);
    return;
  }
  const auto now = std::chrono::steady_clock::now();
  if (!connected_) {
    // Back, but no frame yet: the stall clock starts now, not at the last frame before the outage.
    connected_ = true;
    last_any_frame_ = now;
    return;
  }
  const drivers::CameraInfo info = camera_.Info();
  const double stall_after_s = std::max(options_.stall_after_s, info.rate_hz > 0 ? 3 / info.rate_hz : 0.0);
  const double silent_s = std::chrono::duration<double>(now - last_any_frame_).count();
  if (silent_s < stall_after_s) return;
  char text[96];
  std::snprintf(text, sizeof text, "no frame for %.1f s (the camera is connected)", silent_s);
  Enter(State::kStalled, text);
}

void CameraFeed::Enter(State state, const std::string& message) {
  const auto now = std::chrono::steady_clock::now();
  State was;
  double silent_s = 0;
  {
    std::lock_guard lock(mutex_);
    stats_.last_error = message;
    stats_.health.last_error = message;
    was = state_;
    if (state == was) return;
    state_ = state;
    if (state != State::kStreaming) ++stats_.health.faults;
    silent_s = std::chrono::duration<double>(now - last_good_frame_).count();
    health_changed_ = true;  // under the lock: whoever sees the new state sees the flag
    // The consumers learn of it under the same lock (feed, then mailbox: the order Stats takes),
    // so whoever sees the new state also finds it in every mailbox.
    std::optional<CameraFault> fault;
    if (state != State::kStreaming) fault = CameraFault{StateName(state), message, now};
    for (auto& consumer : consumers_) consumer->SetCameraFault(fault);
  }
  auto log = Logger("camera");
  // One line per fault and per recovery; a camera that flaps (a bad frame among good ones, again
  // and again) gets at most one error line a second, the rest at debug level. The driver logs
  // its reconnect attempts itself.
  if (state == State::kStreaming) {
    if (was != State::kStarting) {
      log->log(fault_logged_ ? spdlog::level::info : spdlog::level::debug, "camera {}: frames again after {:.1f} s",
               camera_.Kind(), silent_s);
    }
    return;
  }
  const bool quiet = now - last_fault_log_ < std::chrono::seconds(1);
  if (!quiet) last_fault_log_ = now;
  fault_logged_ = !quiet;
  log->log(quiet ? spdlog::level::debug : spdlog::level::err, "camera {}: {}: {}", camera_.Kind(),
           StateName(state), message);
}

void CameraFeed::Step() {
  std::optional<drivers::Frame> frame;
  try {
    frame = camera_.Grab(Seconds(options_.grab_timeout_s));
  } catch (const std::exception& error) {
    {
      std::lock_guard lock(mutex_);
      ++stats_.camera_errors;
    }
    connected_ = false;
    Enter(State::kDisconnected, error.what());
    // The driver's Grab may fail fast while disconnected: do not spin.
    loop_.WaitFor(std::chrono::duration<double>(0.05));
    return;
  }
  if (!frame) {  // timeout: the loop beats and checks for a stop
    CheckSilence();
    return;
  }
  last_any_frame_ = std::chrono::steady_clock::now();
  connected_ = true;
  if (const std::string wrong = WrongSize(*frame); !wrong.empty()) {
    {
      std::lock_guard lock(mutex_);
      ++stats_.health.wrong_size_frames;
    }
    Enter(State::kWrongSize, wrong);
    return;
  }
  Stamp(*frame);
  auto shared = std::make_shared<const drivers::Frame>(std::move(*frame));
  Enter(State::kStreaming, "");  // before the time of the last good frame moves: it logs the gap
  {
    std::lock_guard lock(mutex_);
    ++stats_.frames;
    last_good_frame_ = last_any_frame_;
    last_good_frame_utc_ = std::chrono::system_clock::now();
  }
  for (auto& consumer : consumers_) consumer->Put(shared);
}

}  // namespace robotd
