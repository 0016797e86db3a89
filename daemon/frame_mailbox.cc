#include "daemon/frame_mailbox.h"

namespace robotd {

void FrameMailbox::Put(SharedFrame frame) {
  {
    std::lock_guard lock(mutex_);
    if (closed_) return;
    if (latest_ && !latest_taken_) ++missed_;
    latest_ = std::move(frame);
    latest_taken_ = false;
  }
  changed_.notify_all();
}

void FrameMailbox::Close() {
  {
    std::lock_guard lock(mutex_);
    closed_ = true;
  }
  changed_.notify_all();
}

template <typename Ready>
SharedFrame FrameMailbox::Wait(std::chrono::duration<double> timeout, Ready ready) {
  std::unique_lock lock(mutex_);
  const bool got = changed_.wait_for(lock, timeout, [&] { return closed_ || (latest_ && ready(*latest_)); });
  if (!got || closed_) return nullptr;
  latest_taken_ = true;
  ++delivered_;
  return latest_;
}

SharedFrame FrameMailbox::TakeNext(std::chrono::duration<double> timeout) {
  return Wait(timeout, [this](const drivers::Frame&) { return !latest_taken_; });
}

SharedFrame FrameMailbox::FirstExposedAfter(Seconds exposed_after, std::chrono::duration<double> timeout) {
  return Wait(timeout, [exposed_after](const drivers::Frame& frame) { return frame.timestamp > exposed_after; });
}

void FrameMailbox::SetCameraFault(std::optional<CameraFault> fault) {
  std::lock_guard lock(mutex_);
  camera_fault_ = std::move(fault);
}

std::optional<CameraFault> FrameMailbox::camera_fault() const {
  std::lock_guard lock(mutex_);
  return camera_fault_;
}

uint64_t FrameMailbox::missed() const {
  std::lock_guard lock(mutex_);
  return missed_;
}

uint64_t FrameMailbox::delivered() const {
  std::lock_guard lock(mutex_);
  return delivered_;
}

}  // namespace robotd
