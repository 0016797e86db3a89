#pragma once
// One consumer's view of the camera: the newest frame only (DESIGN.md "Data flow" 1). The camera
// feed overwrites the slot with every new frame, so a slow consumer misses frames and nothing
// queues. A consumer waits for "a frame newer than the one I had" (the recognition scheduler) or
// for "the first frame exposed after time T" (a panorama shot after the PTU has settled: a frame
// already in flight when the PTU stopped would be smeared). Thread-safe.
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <string>

#include "core/clock.h"
#include "drivers/frame.h"

namespace robotd {

using SharedFrame = std::shared_ptr<const drivers::Frame>;

// Why no usable frames come, as the camera feed sees it (daemon/camera_feed.h): what a consumer
// waiting in vain (a goal's panorama) needs to fail with a clear reason instead of a bare timeout.
struct CameraFault {
  std::string state;    // "stalled", "wrong_size" or "disconnected"
  std::string message;  // the feed's words when the fault began
  std::chrono::steady_clock::time_point since;
};

class FrameMailbox {
 public:
  explicit FrameMailbox(std::string name) : name_(std::move(name)) {}

  // The feed's side: replaces the slot and wakes waiters.
  void Put(SharedFrame frame);
  // Wakes every waiter for good (the feed stops): waits return nullptr from then on.
  void Close();

  // The newest frame this consumer has not taken yet, waiting at most `timeout` of real time;
  // nullptr on timeout or after Close(). (Not by sequence number: a camera that reconnects may
  // start counting again.)
  SharedFrame TakeNext(std::chrono::duration<double> timeout);
  // The first frame with timestamp > `exposed_after` (the driver set's clock), waiting at most
  // `timeout` of real time. The newest frame in the slot qualifies when it was exposed after T;
  // frames that came and went while nobody looked do not matter, because any frame exposed after
  // T is as good as the first.
  SharedFrame FirstExposedAfter(Seconds exposed_after, std::chrono::duration<double> timeout);

  // The feed's side: the camera's fault, nullopt once frames flow again.
  void SetCameraFault(std::optional<CameraFault> fault);
  std::optional<CameraFault> camera_fault() const;

  const std::string& name() const { return name_; }
  // Frames the feed put here that were overwritten before this consumer took them.
  uint64_t missed() const;
  uint64_t delivered() const;

 private:
  template <typename Ready>
  SharedFrame Wait(std::chrono::duration<double> timeout, Ready ready);

  const std::string name_;
  mutable std::mutex mutex_;
  std::condition_variable changed_;
  SharedFrame latest_;         // guarded by mutex_
  bool latest_taken_ = true;   // the consumer has seen `latest_`
  bool closed_ = false;
  std::optional<CameraFault> camera_fault_;  // guarded by mutex_
  uint64_t missed_ = 0;
  uint64_t delivered_ = 0;
};

}  // namespace robotd
