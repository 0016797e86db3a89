#pragma once
// The `panorama` and `map.add_node` goals (thesis ch. 3.1): sweep the pan-tilt unit, take each shot
// from the camera feed once the unit has settled, project and describe each shot on a worker
// thread while the unit moves on, then register, build the place signature and stitch the image
// for people (written as PNG in the data directory). `map.add_node` then stores the place as a
// node of the topological map (daemon/map_store.h). The algorithms are navigation/'s; this is the
// glue to the devices, the goal's events and the files.
#include <deque>
#include <filesystem>
#include <future>
#include <memory>
#include <optional>
#include <string>

#include "daemon/frame_mailbox.h"
#include "daemon/goal_task.h"
#include "daemon/map_store.h"
#include "drivers/driver_set.h"
#include "navigation/average_landmark_vector.h"
#include "navigation/frame_source.h"
#include "navigation/panorama.h"
#include "navigation/panorama_acquisition.h"
#include "navigation/panorama_stitching.h"

namespace robotd {

struct PanoramaTaskOptions {
  navigation::PanoramaAcquisitionOptions acquisition;
  navigation::PanoramaOptions panorama;
  navigation::PanoramaStitchingOptions stitching;
  // Camera focal length, pixels; 0 takes the camera's own (CameraInfo), which the IIDC and V4L2
  // drivers only know when calibrated: then this must be set.
  double focal_length_px = 0;
  std::filesystem::path output_dir;  // stitched panoramas are written here
  int thumbnail_width_px = 480;      // of a map node's thumbnail
  // false: no stitched image is made or written (the panoramas of localization and homing steps,
  // of which only the place signature is used).
  bool stitch = true;
  void Check() const;
};

// navigation::FrameSource over the navigator's mailbox of the camera feed.
class MailboxFrameSource final : public navigation::FrameSource {
 public:
  MailboxFrameSource(FrameMailbox& mailbox, const Clock& clock) : mailbox_(mailbox), clock_(clock) {}
  std::optional<drivers::Frame> FrameExposedAfter(Seconds after, Seconds timeout) override;

 private:
  FrameMailbox& mailbox_;
  const Clock& clock_;
};

// A goal that needs the camera fails (GoalFailure "device_error", the message saying what the
// camera feed saw) once the camera has been faulty for `grace_s` of real time; one damaged frame
// among good ones does not fail it (chosen: 0.5 s, a few frames at any supported rate).
void RequireCameraFrames(const FrameMailbox& frames, double grace_s = 0.5);
// " (camera stalled: no frame for 1.0 s)" when the camera is faulty, else "".
std::string CameraFaultNote(const FrameMailbox& frames);

class PanoramaTask : public GoalTask {
 public:
  // Throws GoalFailure when the devices cannot take a panorama (no PTU, unknown focal length).
  PanoramaTask(const PanoramaTaskOptions& options, drivers::DriverSet& drivers, FrameMailbox& frames);
  ~PanoramaTask() override;

  std::vector<std::string> Devices() const override { return {"ptu"}; }
  bool Step(const GoalFeedback& feedback) override;
  void Abort() override;
  nlohmann::json Result() const override { return result_; }

  // Once Step() returned false.
  const navigation::Panorama& panorama() const { return *panorama_; }
  const navigation::StitchedPanorama& stitched() const { return *stitched_; }  // when options.stitch

 private:
  void StartWorker();
  void CollectResult();

  PanoramaTaskOptions options_;
  drivers::DriverSet& drivers_;
  FrameMailbox& frames_;
  MailboxFrameSource source_;
  double focal_length_px_ = 0;
  std::unique_ptr<navigation::PanoramaAcquisition> acquisition_;
  std::unique_ptr<navigation::PanoramaBuilder> builder_;
  std::deque<navigation::PanoramaShot> waiting_;  // taken, not yet handed to the builder
  std::future<void> worker_;                      // AddShot of one shot, or Finish + stitching
  bool finishing_ = false;
  std::optional<navigation::Panorama> panorama_;
  std::optional<navigation::StitchedPanorama> stitched_;
  nlohmann::json result_;
  Seconds started_{0};
};

// `map.add_node`: a panorama, then a node named `name` in the map, with its home ALV (of the
// `alv_detectors` features, navigation/node_homing.h) for homing to it later.
class AddNodeTask : public GoalTask {
 public:
  AddNodeTask(std::string name, bool replace, const PanoramaTaskOptions& options, drivers::DriverSet& drivers,
              FrameMailbox& frames, MapStore& map, std::string alv_detectors = "M",
              navigation::AlvOptions alv = {});
  std::vector<std::string> Devices() const override { return {"ptu"}; }
  bool Step(const GoalFeedback& feedback) override;
  void Abort() override { panorama_.Abort(); }
  nlohmann::json Result() const override { return result_; }

 private:
  std::string name_;
  bool replace_;
  int thumbnail_width_px_;
  std::string alv_detectors_;
  navigation::AlvOptions alv_;
  drivers::DriverSet& drivers_;
  MapStore& map_;
  drivers::Pose2D odometry_at_start_;
  std::optional<double> heading_at_start_;
  PanoramaTask panorama_;
  nlohmann::json result_;
};

}  // namespace robotd
