#pragma once
// The camera image for the dashboard: JPEG-encoded on a thread of its own, at a bounded rate, and
// only while someone watches. The camera feed gives it a latest-frame mailbox like any consumer
// (so it never holds the camera loop back: a slow encoder only misses frames); when no page asked
// for a frame within `idle_after_s` the loop encodes nothing. Readers wait for "a frame newer
// than the one I have" (a long poll), so a page gets each encoded frame once, as soon as it exists.
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>

#include "core/loop_thread.h"
#include "daemon/frame_mailbox.h"

namespace robotd {

struct DashboardFramesOptions {
  double max_rate_hz = 5;   // frames encoded per second at most (the issue: a few are enough)
  int jpeg_quality = 75;    // 1..100; 75: about 25 KB for a 640x480 view of the simulated world
  int max_width_px = 640;   // wider frames are scaled down (aspect kept) before encoding
  double idle_after_s = 3;  // stop encoding this long after the last request for a frame
  void Check() const;
};

struct EncodedFrame {
  std::string jpeg;
  uint64_t sequence = 0;                            // the camera frame's sequence number
  double exposure_s = 0;                            // on the driver set's clock, as in `detections` events
  int width_px = 0, height_px = 0;                  // of the camera frame (detection coordinates)
  int encoded_width_px = 0, encoded_height_px = 0;  // of the JPEG
};

class DashboardFrames {
 public:
  DashboardFrames(DashboardFramesOptions options, std::shared_ptr<FrameMailbox> frames);
  ~DashboardFrames();
  DashboardFrames(const DashboardFrames&) = delete;
  DashboardFrames& operator=(const DashboardFrames&) = delete;

  void Start();
  // Ends the loop and wakes every waiting reader (they get null).
  void Stop();
  // The newest encoded frame whose sequence differs from `have` (0: any), waiting at most
  // `timeout` for one; null on timeout or once stopped. Counts as someone watching.
  std::shared_ptr<const EncodedFrame> Next(uint64_t have, std::chrono::duration<double> timeout);
  uint64_t encoded() const;
  bool watched() const;
  const Heartbeat& heartbeat() const { return loop_.heartbeat(); }

 private:
  void Step();
  void Encode(const drivers::Frame& frame);

  const DashboardFramesOptions options_;
  std::shared_ptr<FrameMailbox> frames_;
  std::atomic<int64_t> last_request_ns_{0};            // steady clock; 0: never
  std::chrono::steady_clock::time_point next_encode_;  // loop thread only

  mutable std::mutex mutex_;
  std::condition_variable changed_;
  std::shared_ptr<const EncodedFrame> latest_;  // guarded by mutex_
  uint64_t encoded_ = 0;                        // guarded by mutex_
  bool stopped_ = false;                        // guarded by mutex_
  LoopThread loop_{"dashboard-frames"};
};

}  // namespace robotd
