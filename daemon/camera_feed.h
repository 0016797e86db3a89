#pragma once
// The only caller of Camera::Grab() (DESIGN.md "Data flow" 1): one loop grabs every frame, stamps
// it with what was true at exposure (PTU pose, base odometry, heading) and hands it to every
// consumer's latest-frame mailbox (the recognition scheduler, the navigator's panorama shots).
// The camera driver reconnects by itself (drivers/reconnecting_device.h); the feed only counts
// and reports the faults it sees, so `status` shows them: a camera that is not connected, that
// delivers nothing ("stalled") or frames of another size than it negotiated ("wrong_size": such
// a frame is dropped here, never handed to recognition or panoramas). Every consumer's mailbox
// is told the fault, so a goal waiting for frames fails with the reason.
#include <atomic>
#include <chrono>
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
  // No frame at all for this long (real time) from a camera that says it is connected: the camera
  // is "stalled". At least 3 periods of the camera's nominal rate (chosen: 1 s is 7 frames of the
  // DFW-VL500 at its slowest 7.5 Hz, and 4 grab timeouts).
  double stall_after_s = 1.0;
  void Check() const;
};

// The camera as its frames show it, for `status` and the "stats" stream (docs/protocol.md).
struct CameraFeedHealth {
  // "starting" (no frame yet), "streaming", "stalled", "wrong_size" or "disconnected".
  std::string state = "starting";
  std::string last_error;            // why, while not streaming
  double seconds_since_frame = 0;    // real time since the last good frame (or since the start)
  std::string frames_missing_since;  // UTC ISO 8601 of the last good frame (or the start); empty while streaming
  uint64_t wrong_size_frames = 0;    // dropped since start-up
  uint64_t faults = 0;               // times the state became stalled, wrong_size or disconnected
};

struct CameraFeedStats {
  uint64_t frames = 0;         // frames grabbed
  uint64_t camera_errors = 0;  // failed grabs
  std::string last_error;      // empty once frames flow again
  CameraFeedHealth health;
  struct Consumer {
    std::string name;
    uint64_t delivered = 0, missed = 0;
  };
  std::vector<Consumer> consumers;
};
nlohmann::json ToJson(const CameraFeedHealth& health);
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
  // True once after each change of the camera's state (the daemon then publishes "stats" at once).
  bool TakeHealthChange() { return health_changed_.exchange(false); }
  const Heartbeat& heartbeat() const { return loop_.heartbeat(); }
  drivers::Camera& camera() { return camera_; }

 private:
  enum class State { kStarting, kStreaming, kStalled, kWrongSize, kDisconnected };
  static const char* StateName(State state);  // "starting", "streaming", ... (CameraFeedHealth::state)
  using SteadyTime = std::chrono::steady_clock::time_point;

  void Step();
  void Stamp(drivers::Frame& frame);
  // A grab that returned nothing: a disconnected camera, or one silent for too long.
  void CheckSilence();
  // Why the frame cannot be used ("" when it can): not the size the camera negotiated.
  std::string WrongSize(const drivers::Frame& frame) const;
  // Records the state; a change is logged, counted, told to every mailbox and flagged.
  void Enter(State state, const std::string& message);

  const CameraFeedOptions options_;
  drivers::Camera& camera_;
  drivers::PanTilt* pan_tilt_;
  drivers::Base* base_;
  drivers::Heading* heading_;
  std::vector<std::shared_ptr<FrameMailbox>> consumers_;  // fixed once started

  mutable std::mutex mutex_;
  CameraFeedStats stats_;  // guarded by mutex_ (consumers filled in by Stats())
  State state_ = State::kStarting;  // guarded by mutex_
  SteadyTime last_good_frame_{};    // guarded by mutex_ (the start before the first)
  std::chrono::system_clock::time_point last_good_frame_utc_{};  // guarded by mutex_
  SteadyTime last_any_frame_{};  // loop thread only: good or wrong-size, or when the camera came back
  bool connected_ = true;        // loop thread only: the camera was connected at the last look
  SteadyTime last_fault_log_{};  // loop thread only: the last fault logged as an error
  bool fault_logged_ = false;    // loop thread only: the current fault was
  std::atomic<bool> health_changed_{false};
  std::optional<drivers::PanTiltPose> last_ptu_;  // loop thread only
  Seconds last_ptu_poll_{-1e9};
  LoopThread loop_{"camera"};
};

}  // namespace robotd
