#pragma once
// What a localization or homing step sees: the place signature of a panorama swept with the
// pan-tilt unit (thesis ch. 3.1), or of the one current camera view (single-image mode, ch. 3.4.2),
// with the odometry and heading at capture. Step-wise like every goal's work: the panorama's
// shots are processed on its worker while the unit moves, a single view is described on a worker
// thread, so Step() never blocks the navigator for long.
#include <future>
#include <memory>
#include <optional>

#include "daemon/frame_mailbox.h"
#include "daemon/goal_task.h"
#include "daemon/panorama_task.h"
#include "drivers/driver_set.h"
#include "navigation/place_signature.h"

namespace robotd {

class PlaceCapture {
 public:
  // `single`: one view instead of a sweep (a robot without a pan-tilt unit can still localize).
  // Throws GoalFailure when the devices cannot do it.
  PlaceCapture(const PanoramaTaskOptions& options, bool single, drivers::DriverSet& drivers, FrameMailbox& frames);
  ~PlaceCapture();

  bool Step(const GoalFeedback& feedback);  // false once signature() is ready
  void Abort();

  const navigation::PlaceSignature& signature() const { return signature_; }
  drivers::Pose2D odometry() const { return odometry_; }     // at the start of the capture
  std::optional<double> heading_rad() const { return heading_; }  // Heading source, at the start
  double elapsed_s() const { return elapsed_s_; }
  nlohmann::json panorama_result() const;  // the panorama's result (shots, timings), or the view's

 private:
  drivers::DriverSet& drivers_;
  FrameMailbox& frames_;
  bool single_;
  std::string detectors_;
  double focal_length_px_ = 0;
  std::unique_ptr<PanoramaTask> panorama_;
  std::future<navigation::PlaceSignature> view_;
  navigation::PlaceSignature signature_;
  drivers::Pose2D odometry_;
  std::optional<double> heading_;
  Seconds started_{0};
  double elapsed_s_ = 0;
  nlohmann::json view_result_;
};

}  // namespace robotd
