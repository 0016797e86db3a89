#pragma once
// The only caller of Camera::Grab() (DESIGN.md "Data flow" 1): one loop grabs every frame, stamps
// it with what was true at exposure (PTU pose, base odometry, heading) and hands it to every
// consumer's latest-frame mailbox (the recognition scheduler, the navigator's panorama shots).
// The camera driver reconnects by itself (drivers/reconnecting_device.h); the feed only counts
// and reports the faults it sees, so `status` shows them.
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/loop_thread.h"
#include "daemon/frame_mailbox.h"
#include "drivers/base.h"
#include "drivers/camera.h"
#include "drivers/heading.h"
#include "drivers/pan_tilt.h"

namespace robotd {

struct CameraFeedOptions {
  // Longest wait inside Camera::Grab, seconds of the driver set's clock: bounds how late a stop
  // request or the heartbeat can be (chosen: 0.25 s, well inside the 2 s watchdog margin).
  double grab_timeout_s = 0.25;
  // How often the PTU position is read for frames whose camera does not report it, seconds: a
  // PTU-46 position query is one serial round trip (chosen: 10 Hz keeps the 9600 baud link free
  // for moves). 0 never reads it.
  double ptu_poll_period_s = 0.1;
  void Check() const;
};

struct CameraFeedStats {
  uint64_t frames = 0;         // frames grabbed
  uint64_t camera_errors = 0;  // failed grabs
  std::string last_error;      // empty once frames flow again
  struct Consumer {
    std::string name;
    uint64_t delivered = 0, missed = 0;
  };
  std::vector<Consumer> consumers;
};
nlohmann::json ToJson(const CameraFeedStats& stats);

class CameraFeed {
 public:
  // Null pan_tilt/base/heading: that stamp is left empty. The devices must outlive the feed.
  CameraFeed(CameraFeedOptions options, drivers::Camera& camera, drivers::PanTilt* pan_tilt,
             drivers::Base* base, drivers::Heading* heading);
  ~CameraFeed();
  CameraFeed(const CameraFeed&) = delete;
  CameraFeed& operator=(const CameraFeed&) = delete;

  // A new consumer; call before Start().
  std::shared_ptr<FrameMailbox> AddConsumer(std::string name);
  void Start();
  // Stops the loop and closes every mailbox (waiting consumers return at once).
  void Stop();
  CameraFeedStats Stats() const;
  const Heartbeat& heartbeat() const { return loop_.heartbeat(); }
  drivers::Camera& camera() { return camera_; }

 private:
  void Step();
  void Stamp(drivers::Frame& frame);

  const CameraFeedOptions options_;
  drivers::Camera& camera_;
  drivers::PanTilt* pan_tilt_;
  drivers::Base* base_;
  drivers::Heading* heading_;
  std::vector<std::shared_ptr<FrameMailbox>> consumers_;  // fixed once started

  mutable std::mutex mutex_;
  CameraFeedStats stats_;  // guarded by mutex_ (consumers filled in by Stats())
  bool in_outage_ = false;
  std::optional<drivers::PanTiltPose> last_ptu_;  // loop thread only
  Seconds last_ptu_poll_{-1e9};
  LoopThread loop_{"camera"};
};

}  // namespace robotd
