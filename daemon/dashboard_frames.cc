#include "daemon/dashboard_frames.h"

#include <cmath>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "core/options_check.h"

namespace robotd {
namespace dashboard_frames_cc {

int64_t NowNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

}  // namespace dashboard_frames_cc

void DashboardFramesOptions::Check() const {
  OptionsCheck("DashboardFramesOptions")
      .InRange("max_rate_hz", max_rate_hz, 0.1, 30)
      .InRange("jpeg_quality", jpeg_quality, 1, 100)
      .InRange("max_width_px", max_width_px, 16, 8192)
      .InRange("idle_after_s", idle_after_s, 0.1, 3600);
}

DashboardFrames::DashboardFrames(DashboardFramesOptions options, std::shared_ptr<FrameMailbox> frames)
    : options_(options), frames_(std::move(frames)) {
  options_.Check();
}

DashboardFrames::~DashboardFrames() { Stop(); }

void DashboardFrames::Start() {
  {
    std::lock_guard lock(mutex_);
    stopped_ = false;
  }
  loop_.Start([this] { Step(); });
}

void DashboardFrames::Stop() {
  {
    std::lock_guard lock(mutex_);
    stopped_ = true;
  }
  changed_.notify_all();
  loop_.Stop();
}

bool DashboardFrames::watched() const {
  const int64_t last = last_request_ns_.load();
  return last != 0 && static_cast<double>(dashboard_frames_cc::NowNs() - last) * 1e-9 < options_.idle_after_s;
}

void DashboardFrames::Step() {
  if (!watched()) {
    // Nobody looks: nothing is encoded (Next() wakes the loop when a page asks again).
    loop_.WaitFor(std::chrono::milliseconds(250));
    return;
  }
  const auto now = std::chrono::steady_clock::now();
  if (now < next_encode_) {
    loop_.WaitFor(next_encode_ - now);
    return;
  }
  // Bounded so that a stop request or the heartbeat is never late by more than this.
  SharedFrame frame = frames_->TakeNext(std::chrono::milliseconds(250));
  if (!frame || frame->image.empty()) return;
  next_encode_ =
      std::chrono::steady_clock::now() + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                             std::chrono::duration<double>(1.0 / options_.max_rate_hz));
  Encode(*frame);
}

void DashboardFrames::Encode(const drivers::Frame& frame) {
  auto encoded = std::make_shared<EncodedFrame>();
  encoded->sequence = frame.sequence;
  encoded->exposure_s = frame.timestamp.count();
  encoded->width_px = frame.image.cols;
  encoded->height_px = frame.image.rows;
  cv::Mat image = frame.image;
  if (image.cols > options_.max_width_px) {
    const double scale = static_cast<double>(options_.max_width_px) / image.cols;
    cv::resize(
        frame.image, image,
        cv::Size(options_.max_width_px, std::max(1, static_cast<int>(std::lround(image.rows * scale)))), 0, 0,
        cv::INTER_AREA);
  }
  encoded->encoded_width_px = image.cols;
  encoded->encoded_height_px = image.rows;
  std::vector<uchar> bytes;
  if (!cv::imencode(".jpg", image, bytes, {cv::IMWRITE_JPEG_QUALITY, options_.jpeg_quality})) {
    throw std::runtime_error("JPEG encoding of frame " + std::to_string(frame.sequence) + " failed");
  }
  encoded->jpeg.assign(bytes.begin(), bytes.end());
  {
    std::lock_guard lock(mutex_);
    latest_ = std::move(encoded);
    ++encoded_;
  }
  changed_.notify_all();
}

std::shared_ptr<const EncodedFrame> DashboardFrames::Next(uint64_t have,
                                                          std::chrono::duration<double> timeout) {
  const bool was_watched = watched();
  last_request_ns_.store(dashboard_frames_cc::NowNs());
  if (!was_watched) loop_.Wake();
  std::unique_lock lock(mutex_);
  // A frame encoded before the page went away is stale: wait for a fresh one after an idle spell.
  if (!was_watched && latest_ && latest_->sequence != have) have = latest_->sequence;
  changed_.wait_for(lock, timeout, [&] { return stopped_ || (latest_ && latest_->sequence != have); });
  if (stopped_ || !latest_ || latest_->sequence == have) return nullptr;
  return latest_;
}

uint64_t DashboardFrames::encoded() const {
  std::lock_guard lock(mutex_);
  return encoded_;
}

}  // namespace robotd
