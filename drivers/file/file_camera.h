#pragma once
// A camera that replays a recorded dataset: a directory of images (in file-name order, so name
// them with zero-padded numbers) or a video file (anything OpenCV's VideoCapture reads). This is
// how datasets are fed to the daemon. At a set rate it behaves like a live camera (frames whose
// time passed while nobody grabbed are skipped, and the sequence number shows the gap); at rate 0
// every Grab returns the next frame at once, so an evaluation sees every frame.
#include <filesystem>
#include <memory>
#include <mutex>
#include <opencv2/videoio.hpp>
#include <string>
#include <vector>

#include "core/config_reader.h"
#include "drivers/camera.h"
#include "drivers/image_conversion.h"

namespace robotd::drivers {

struct FileCameraOptions {
  std::filesystem::path path;             // image directory or video file (required)
  double rate_hz = 30;                    // replay rate in frames/s; 0 = as fast as consumed
  bool loop = false;                      // start again after the last frame
  OutputColor color = OutputColor::kBgr;  // "bgr" or "gray"
  int width_px = 0;                       // resize every frame to this size; 0 = keep the file's size
  int height_px = 0;
  // Throws std::invalid_argument naming the field (core/options_check.h).
  void Check() const;
};

// Keys: path, rate_hz, loop, color, width_px, height_px. A relative path is taken from the
// daemon's working directory.
FileCameraOptions ReadFileCameraOptions(ConfigSection section);

// The images of a directory that the file camera replays, in replay order.
std::vector<std::filesystem::path> ListImageFiles(const std::filesystem::path& directory);

class FileCamera final : public Camera {
 public:
  FileCamera(FileCameraOptions options, std::shared_ptr<Clock> clock);
  // Lists the directory or opens the video and reads its first frame (for the size); throws
  // DriverError when there is nothing to replay.
  void Open() override;
  void Close() override;
  // nullopt after the last frame when not looping. A file that cannot be decoded throws
  // DriverError naming it; the next Grab goes on with the following frame.
  std::optional<Frame> Grab(Seconds timeout) override;
  CameraInfo Info() const override;
  DeviceHealth Health() const override;

 private:
  // Reads replay index `index` (counting across loops); empty Mat at the end of the data.
  cv::Mat ReadIndex(uint64_t index);
  cv::Mat ReadVideoIndex(uint64_t index);
  cv::Mat Finish(const cv::Mat& decoded) const;
  void OpenVideo();

  const FileCameraOptions options_;
  const std::shared_ptr<Clock> clock_;
  const std::string name_;
  mutable std::mutex mutex_;
  bool open_ = false;
  bool is_video_ = false;
  bool reported_end_ = false;
  std::vector<std::filesystem::path> files_;
  cv::VideoCapture video_;
  uint64_t video_next_ = 0;  // replay index the video's next read() returns
  uint64_t next_index_ = 0;  // replay index of the next frame Grab may return
  Seconds start_{0};
  CameraInfo info_;
  DeviceHealth health_;
};

}  // namespace robotd::drivers
