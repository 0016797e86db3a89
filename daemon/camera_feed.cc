#include "daemon/camera_feed.h"

#include <stdexcept>

#include "core/logging.h"
#include "core/options_check.h"

namespace robotd {

void CameraFeedOptions::Check() const {
  OptionsCheck("CameraFeedOptions")
      .That(grab_timeout_s > 0 && grab_timeout_s <= 2, "grab_timeout_s",
            "must be in (0, 2], got " + FormatOptionNumber(grab_timeout_s))
      .InRange("ptu_poll_period_s", ptu_poll_period_s, 0, 10);
}

nlohmann::json ToJson(const CameraFeedStats& stats) {
  nlohmann::json consumers = nlohmann::json::object();
  for (const auto& consumer : stats.consumers) {
    consumers[consumer.name] = {{"delivered", consumer.delivered}, {"missed", consumer.missed}};
  }
  return {{"frames", stats.frames},
          {"camera_errors", stats.camera_errors},
          {"last_error", stats.last_error},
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

void CameraFeed::Step() {
  std::optional<drivers::Frame> frame;
  try {
    frame = camera_.Grab(Seconds(options_.grab_timeout_s));
  } catch (const std::exception& error) {
    {
      std::lock_guard lock(mutex_);
      ++stats_.camera_errors;
      stats_.last_error = error.what();
    }
    // One error line per outage; the driver logs its reconnect attempts itself.
    if (!in_outage_) Logger("camera")->error("camera {}: {}", camera_.Kind(), error.what());
    in_outage_ = true;
    // The driver's Grab may fail fast while disconnected: do not spin.
    loop_.WaitFor(std::chrono::duration<double>(0.05));
    return;
  }
  if (!frame) return;  // timeout: the loop beats and checks for a stop
  if (in_outage_) {
    Logger("camera")->info("camera {}: frames again", camera_.Kind());
    in_outage_ = false;
  }
  Stamp(*frame);
  auto shared = std::make_shared<const drivers::Frame>(std::move(*frame));
  {
    std::lock_guard lock(mutex_);
    ++stats_.frames;
    stats_.last_error.clear();
  }
  for (auto& consumer : consumers_) consumer->Put(shared);
}

}  // namespace robotd
