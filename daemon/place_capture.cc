#include "daemon/place_capture.h"

#include <chrono>

#include "core/units.h"
#include "navigation/view_signature.h"

namespace robotd {

PlaceCapture::PlaceCapture(const PanoramaTaskOptions& options, bool single, drivers::DriverSet& drivers,
                           FrameMailbox& frames)
    : drivers_(drivers), frames_(frames), single_(single), detectors_(options.panorama.detectors) {
  started_ = drivers_.clock->Now();
  if (drivers_.base) odometry_ = drivers_.base->State().odometry;
  if (drivers_.heading) heading_ = drivers_.heading->YawRad();
  if (!single_) {
    PanoramaTaskOptions sweep = options;
    sweep.stitch = false;  // only the signature is used
    panorama_ = std::make_unique<PanoramaTask>(sweep, drivers_, frames_);
    return;
  }
  focal_length_px_ = options.focal_length_px > 0 ? options.focal_length_px : drivers_.camera->Info().focal_length_px;
  if (!(focal_length_px_ > 0)) {
    throw GoalFailure("not_supported", "the camera's focal length is unknown: set navigation.focal_length_px");
  }
}

PlaceCapture::~PlaceCapture() {
  if (view_.valid()) view_.wait();
}

bool PlaceCapture::Step(const GoalFeedback& feedback) {
  if (panorama_) {
    if (panorama_->Step(feedback)) return true;
    signature_ = panorama_->panorama().signature;
    elapsed_s_ = (drivers_.clock->Now() - started_).count();
    return false;
  }
  if (!view_.valid()) {
    RequireCameraFrames(frames_);
    // The first frame exposed from now on: not one already in flight when the robot stopped.
    SharedFrame frame = frames_.FirstExposedAfter(drivers_.clock->Now(), std::chrono::milliseconds(100));
    if (!frame) {
      if ((drivers_.clock->Now() - started_).count() > 2.0) {
        throw GoalFailure("device_error",
                          "no camera frame for 2 s: the camera does not deliver" + CameraFaultNote(frames_));
      }
      return true;
    }
    const double pan_rad = frame->ptu_at_exposure ? frame->ptu_at_exposure->pan_rad : 0.0;
    view_result_ = {{"mode", "single"}, {"frame", frame->sequence}, {"pan_deg", pan_rad / kDegree}};
    feedback({{"phase", "view"}, {"frame", frame->sequence}});
    view_ = std::async(std::launch::async, [frame, pan_rad, f = focal_length_px_, detectors = detectors_] {
      return navigation::SignatureOfView(frame->image, f, detectors, pan_rad);
    });
    return true;
  }
  if (view_.wait_for(std::chrono::milliseconds(50)) != std::future_status::ready) return true;
  try {
    signature_ = view_.get();
  } catch (const std::exception& error) {
    throw GoalFailure("internal", std::string("describing the camera view failed: ") + error.what());
  }
  elapsed_s_ = (drivers_.clock->Now() - started_).count();
  return false;
}

void PlaceCapture::Abort() {
  if (panorama_) panorama_->Abort();
}

nlohmann::json PlaceCapture::panorama_result() const {
  nlohmann::json result = panorama_ ? panorama_->Result() : view_result_;
  result["features"] = signature_.size();
  result["capture_s"] = elapsed_s_;
  return result;
}

}  // namespace robotd
