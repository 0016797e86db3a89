#include "drivers/file/file_camera.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <set>

#include "core/locked_copy.h"
#include "core/logging.h"
#include "core/options_check.h"
#include "core/text_case.h"
#include "drivers/frame_pacing.h"

namespace robotd::drivers {
namespace fs = std::filesystem;

void FileCameraOptions::Check() const {
  const OptionsCheck check("FileCameraOptions");
  check.NotEmpty("path", path.string())
      .InRange("rate_hz", rate_hz, 0, 1000)
      .InRange("width_px", width_px, 0, 8192)
      .InRange("height_px", height_px, 0, 8192)
      .That((width_px == 0) == (height_px == 0), "height_px",
            "set both width_px and height_px, or neither (got " + std::to_string(width_px) + "x" +
                std::to_string(height_px) + ")");
}

FileCameraOptions ReadFileCameraOptions(ConfigSection section) {
  FileCameraOptions options;
  const std::string path = section.String("path", "");
  if (path.empty()) section.Fail("path", "the file camera needs `path`: an image directory or a video file");
  options.path = path;
  options.rate_hz = section.Number("rate_hz", options.rate_hz, 0, 1000);
  options.loop = section.Bool("loop", options.loop);
  options.color =
      section.Choice("color", "bgr", {"bgr", "gray"}) == "gray" ? OutputColor::kGray : OutputColor::kBgr;
  options.width_px = static_cast<int>(section.Integer("width_px", 0, 0, 8192));
  options.height_px = static_cast<int>(section.Integer("height_px", 0, 0, 8192));
  if ((options.width_px == 0) != (options.height_px == 0)) {
    section.Fail(options.width_px == 0 ? "width_px" : "height_px",
                 "set both width_px and height_px, or neither");
  }
  return CheckedOptions(section, options);
}

std::vector<fs::path> ListImageFiles(const fs::path& directory) {
  static const std::set<std::string> kExtensions = {".png",  ".jpg", ".jpeg", ".bmp", ".tif",
                                                    ".tiff", ".pgm", ".ppm",  ".pnm", ".webp"};
  std::vector<fs::path> files;
  for (const fs::directory_entry& entry : fs::directory_iterator(directory)) {
    if (!entry.is_regular_file()) continue;
    const std::string extension = ToLowerAscii(entry.path().extension().string());
    if (kExtensions.count(extension) != 0) files.push_back(entry.path());
  }
  std::sort(files.begin(), files.end(), [](const fs::path& a, const fs::path& b) {
    return a.filename().string() < b.filename().string();
  });
  return files;
}

FileCamera::FileCamera(FileCameraOptions options, std::shared_ptr<Clock> clock)
    : Camera("file"),
      options_(std::move(options)),
      clock_(std::move(clock)),
      name_("file camera " + options_.path.string()) {
  options_.Check();
}

void FileCamera::OpenVideo() {
  video_.release();
  // FFmpeg only: the other back-ends guess (CAP_IMAGES takes "x_%02d.png" for an image series).
  if (!video_.open(options_.path.string(), cv::CAP_FFMPEG))
    throw DriverError(name_, "OpenCV cannot open it as a video");
}

void FileCamera::Open() {
  std::lock_guard lock(mutex_);
  std::error_code error;
  const bool is_directory = fs::is_directory(options_.path, error);
  if (!is_directory && !fs::is_regular_file(options_.path, error)) {
    throw DriverError(name_, "no such directory or file");
  }
  is_video_ = !is_directory;
  files_.clear();
  next_index_ = 0;
  video_next_ = 0;
  reported_end_ = false;
  if (is_video_) {
    OpenVideo();
  } else {
    files_ = ListImageFiles(options_.path);
    if (files_.empty()) throw DriverError(name_, "the directory holds no image files");
  }
  // The first frame gives the size; reading it again on the first Grab keeps the code simple.
  const cv::Mat first = ReadIndex(0);
  if (first.empty()) throw DriverError(name_, "the first frame cannot be read");
  info_.width_px = first.cols;
  info_.height_px = first.rows;
  info_.rate_hz = options_.rate_hz;
  if (is_video_) {
    OpenVideo();
    video_next_ = 0;
  }
  start_ = clock_->Now();
  open_ = true;
  health_.connected = true;
  health_.last_error.clear();
  Logger("camera")->info(
      "{}: replaying {} at {}", name_,
      is_video_ ? std::string("a video") : std::to_string(files_.size()) + " images",
      options_.rate_hz > 0 ? fmt::format("{} Hz", options_.rate_hz) : "the consumer's pace");
}

void FileCamera::Close() {
  std::lock_guard lock(mutex_);
  open_ = false;
  health_.connected = false;
  video_.release();
}

cv::Mat FileCamera::Finish(const cv::Mat& decoded) const {
  cv::Mat image = decoded;
  if (options_.width_px > 0 && (image.cols != options_.width_px || image.rows != options_.height_px)) {
    cv::resize(image, image, cv::Size(options_.width_px, options_.height_px), 0, 0, cv::INTER_AREA);
  }
  if (options_.color == OutputColor::kGray && image.channels() == 3) {
    cv::cvtColor(image, image, cv::COLOR_BGR2GRAY);
  } else if (options_.color == OutputColor::kBgr && image.channels() == 1) {
    cv::cvtColor(image, image, cv::COLOR_GRAY2BGR);
  }
  // Decoded frames may share the capture's buffer; a Frame owns its pixels.
  return image.data == decoded.data ? image.clone() : image;
}

cv::Mat FileCamera::ReadVideoIndex(uint64_t index) {
  cv::Mat decoded;
  bool restarted = false;
  while (true) {
    const bool more = video_next_ < index ? video_.grab() : video_.read(decoded);
    if (more) {
      if (video_next_++ == index) return Finish(decoded);
      restarted = false;
      continue;
    }
    // The end of one pass.
    if (!options_.loop) return cv::Mat();
    if (restarted) throw DriverError(name_, "the video yields no frames after reopening");
    OpenVideo();
    restarted = true;
  }
}

cv::Mat FileCamera::ReadIndex(uint64_t index) {
  if (is_video_) return ReadVideoIndex(index);
  if (!options_.loop && index >= files_.size()) return cv::Mat();
  const fs::path& file = files_[index % files_.size()];
  const cv::Mat decoded = cv::imread(file.string(), cv::IMREAD_COLOR);
  if (decoded.empty()) throw DriverError(name_, "cannot decode " + file.filename().string());
  return Finish(decoded);
}

std::optional<Frame> FileCamera::Grab(Seconds timeout) {
  std::unique_lock lock(mutex_);
  if (!open_) throw DriverError(name_, "not open");
  uint64_t index = next_index_;
  Seconds due = clock_->Now();
  if (options_.rate_hz > 0) {
    const Seconds period(1.0 / options_.rate_hz);
    const std::optional<uint64_t> due_index =
        AwaitDueFrame(*clock_, lock, start_, period, next_index_, timeout);
    if (!due_index) return std::nullopt;
    if (!open_) throw DriverError(name_, "closed while waiting for a frame");
    index = *due_index;
    due = start_ + period * static_cast<double>(index);
  }
  next_index_ = index + 1;
  cv::Mat image;
  try {
    image = ReadIndex(index);
  } catch (const DriverError& e) {
    ++health_.errors;
    health_.last_error = e.what();
    throw;
  }
  if (image.empty()) {
    next_index_ = index;  // stay at the end
    if (!reported_end_) Logger("camera")->info("{}: end of the replay after {} frames", name_, index);
    reported_end_ = true;
    lock.unlock();
    clock_->SleepFor(timeout);
    return std::nullopt;
  }
  Frame frame;
  frame.image = std::move(image);
  frame.timestamp = due;
  frame.sequence = index + 1;
  return frame;
}

CameraInfo FileCamera::Info() const { return LockedCopy(mutex_, info_); }

DeviceHealth FileCamera::Health() const { return LockedCopy(mutex_, health_); }

}  // namespace robotd::drivers
