#include "daemon/panorama_task.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include <opencv2/imgcodecs.hpp>

#include "core/logging.h"
#include "core/options_check.h"
#include "core/units.h"
#include "core/utc_time.h"
#include "drivers/sim/simulation.h"
#include "navigation/node_homing.h"
#include "navigation/panorama_node.h"
#include "navigation/shot_registration.h"

namespace robotd {

namespace {

double WallSecondsSinceEpoch() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

}  // namespace

void PanoramaTaskOptions::Check() const {
  acquisition.Check();
  panorama.Check();
  stitching.Check();
  OptionsCheck check("PanoramaTaskOptions");
  check.AtLeast("focal_length_px", focal_length_px, 0);
  check.NotEmpty("output_dir", output_dir.native());
  check.InRange("thumbnail_width_px", thumbnail_width_px, 16, 4096);
}

std::optional<drivers::Frame> MailboxFrameSource::FrameExposedAfter(Seconds after, Seconds timeout) {
  // A simulated clock may run faster than real time, but the camera still renders (or reads) its
  // frames in real time: never wait less than the timeout's real-time length.
  SharedFrame frame = mailbox_.FirstExposedAfter(after, std::max(clock_.ToRealTime(timeout), timeout));
  if (!frame) return std::nullopt;
  return *frame;  // the image is shared, not copied
}

void RequireCameraFrames(const FrameMailbox& frames, double grace_s) {
  const std::optional<CameraFault> fault = frames.camera_fault();
  if (!fault) return;
  const double lasted_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - fault->since).count();
  if (lasted_s < grace_s) return;
  throw GoalFailure("device_error", "the camera is " + fault->state + " (for " +
                                        FormatOptionNumber(std::round(lasted_s * 10) / 10) +
                                        " s): " + fault->message);
}

std::string CameraFaultNote(const FrameMailbox& frames) {
  const std::optional<CameraFault> fault = frames.camera_fault();
  return fault ? " (camera " + fault->state + ": " + fault->message + ")" : "";
}

PanoramaTask::PanoramaTask(const PanoramaTaskOptions& options, drivers::DriverSet& drivers, FrameMailbox& frames)
    : options_(options), drivers_(drivers), frames_(frames), source_(frames, *drivers.clock) {
  options_.Check();
  if (!drivers_.pan_tilt) {
    throw GoalFailure("not_supported", "a panorama needs a pan-tilt unit, and [ptu] driver is \"none\"");
  }
  const drivers::CameraInfo camera = drivers_.camera->Info();
  focal_length_px_ = options_.focal_length_px > 0 ? options_.focal_length_px : camera.focal_length_px;
  if (!(focal_length_px_ > 0)) {
    throw GoalFailure("not_supported", "the camera's focal length is unknown: set navigation.focal_length_px");
  }
  if (camera.width_px <= 0) throw GoalFailure("device_error", "the camera has not reported its image size yet");
  if (!drivers_.pan_tilt->Health().connected) {
    throw GoalFailure("device_error", "the pan-tilt unit is not connected: " + drivers_.pan_tilt->Health().last_error);
  }
  try {
    acquisition_ = std::make_unique<navigation::PanoramaAcquisition>(
        *drivers_.pan_tilt, source_, *drivers_.clock, focal_length_px_, camera.width_px, options_.acquisition);
  } catch (const std::invalid_argument& error) {
    throw GoalFailure("not_supported", std::string("cannot plan the sweep: ") + error.what());
  }
  builder_ = std::make_unique<navigation::PanoramaBuilder>(focal_length_px_, acquisition_->plan(), options_.panorama);
  started_ = drivers_.clock->Now();
}

PanoramaTask::~PanoramaTask() {
  if (worker_.valid()) worker_.wait();  // the worker uses the builder
}

void PanoramaTask::StartWorker() {
  if (!waiting_.empty()) {
    worker_ = std::async(std::launch::async, [this, shot = std::move(waiting_.front())] { builder_->AddShot(shot); });
    waiting_.pop_front();
  } else if (acquisition_->Done() && !finishing_) {
    finishing_ = true;
    worker_ = std::async(std::launch::async, [this] {
      panorama_ = builder_->Finish();
      if (options_.stitch) stitched_ = navigation::StitchPanorama(*panorama_, options_.stitching);
    });
  }
}

bool PanoramaTask::Step(const GoalFeedback& feedback) {
  if (!acquisition_->Done()) RequireCameraFrames(frames_);
  if (worker_.valid()) {
    if (worker_.wait_for(std::chrono::milliseconds(acquisition_->Done() ? 50 : 0)) == std::future_status::ready) {
      worker_.get();  // rethrows what the processing threw
    }
  }
  if (!acquisition_->Done()) {
    const int before = acquisition_->shots_taken();
    try {
      acquisition_->Step();
    } catch (const navigation::PanoramaAcquisitionError& error) {
      throw GoalFailure("device_error", error.what() + CameraFaultNote(frames_));
    }
    if (std::optional<navigation::PanoramaShot> shot = acquisition_->TakeNewShot()) waiting_.push_back(std::move(*shot));
    if (acquisition_->shots_taken() != before) {
      feedback({{"phase", "panorama"}, {"shot", acquisition_->shots_taken()}, {"shots", acquisition_->shot_count()}});
    }
  }
  if (!worker_.valid()) StartWorker();
  if (finishing_ && !worker_.valid()) {
    CollectResult();
    return false;
  }
  return true;
}

void PanoramaTask::Abort() {
  try {
    drivers_.pan_tilt->Halt();
  } catch (const std::exception& error) {
    Logger("navigator")->warn("halting the pan-tilt unit failed: {}", error.what());
  }
}

void PanoramaTask::CollectResult() {
  std::filesystem::path path;
  if (stitched_) {
    std::error_code ec;
    std::filesystem::create_directories(options_.output_dir, ec);
    path = options_.output_dir / ("panorama-" + UtcFileStamp() + ".png");
    if (!cv::imwrite(path.string(), stitched_->image)) {
      throw GoalFailure("io_error", "cannot write the panorama to " + path.string());
    }
  }
  const navigation::SweepPlan& plan = acquisition_->plan();
  nlohmann::json shots = nlohmann::json::array();
  for (size_t i = 0; i < panorama_->shots.size(); ++i) {
    const navigation::PanoramaShot& shot = panorama_->shots[i];
    shots.push_back({{"commanded_pan_deg", shot.commanded_pan_rad / kDegree},
                     {"pan_deg", shot.ptu.pan_rad / kDegree},
                     {"features", panorama_->shot_features[i].size()}});
  }
  nlohmann::json registrations = nlohmann::json::array();
  nlohmann::json methods = {{"features", 0}, {"edges", 0}, {"ptu", 0}};
  for (const navigation::ShotRegistration& r : panorama_->registrations) {
    const std::string method(navigation::RegistrationMethodName(r.method));
    methods[method] = methods[method].get<int>() + 1;
    registrations.push_back({{"method", method},
                             {"pan_deg", r.pan_rad(panorama_->focal_length_px) / kDegree},
                             {"reported_pan_deg", r.reported_pan_rad / kDegree},
                             {"inliers", r.feature_inliers}});
  }
  const navigation::PanoramaStageTimes& all = panorama_->all_shots;
  const navigation::PanoramaStageTimes& last = panorama_->after_last_shot;
  const double stitching_ms = stitched_ ? stitched_->cpu_ms : 0.0;
  result_ = {{"shots", shots},
             {"registrations", registrations},
             {"methods", methods},
             {"features", panorama_->signature.size()},
             {"detectors", panorama_->signature.detectors},
             {"closes_circle", plan.closes_circle},
             {"uncovered_deg", plan.uncovered_rad / kDegree},
             {"timings",
              {{"acquisition_s", acquisition_->elapsed_s()},
               {"total_s", (drivers_.clock->Now() - started_).count()},
               {"cpu_ms",
                {{"projection", all.projection_ms},
                 {"features", all.features_ms},
                 {"registration", all.registration_ms},
                 {"signature", all.signature_ms},
                 {"stitching", stitching_ms}}},
               {"after_last_shot_cpu_ms", last.total_ms() + stitching_ms}}}};
  if (stitched_) {
    result_["path"] = path.string();
    result_["width_px"] = stitched_->image.cols;
    result_["height_px"] = stitched_->image.rows;
  }
}

AddNodeTask::AddNodeTask(std::string name, bool replace, const PanoramaTaskOptions& options,
                         drivers::DriverSet& drivers, FrameMailbox& frames, MapStore& map, std::string alv_detectors,
                         navigation::AlvOptions alv)
    : name_(std::move(name)),
      replace_(replace),
      thumbnail_width_px_(options.thumbnail_width_px),
      alv_detectors_(std::move(alv_detectors)),
      alv_(alv),
      drivers_(drivers),
      map_(map),
      panorama_(options, drivers, frames) {
  if (!options.stitch) throw std::invalid_argument("AddNodeTask: a map node needs the stitched panorama (stitch)");
  if (auto error = map_.load_error()) throw GoalFailure("map_error", "the map cannot be changed: " + *error);
  const bool exists = map_.Read([&](const navigation::TopologicalMap& m) { return m.Find(name_) != nullptr; });
  if (exists && !replace_) {
    throw GoalFailure("exists", "the map already has a node \"" + name_ + "\" (replace: true replaces it)");
  }
  // The robot stands still during the sweep: its pose now is its pose at capture.
  if (drivers_.base) odometry_at_start_ = drivers_.base->State().odometry;
  if (drivers_.heading) heading_at_start_ = drivers_.heading->YawRad();
}

bool AddNodeTask::Step(const GoalFeedback& feedback) {
  if (panorama_.Step(feedback)) return true;
  std::optional<drivers::Pose2D> true_pose;
  if (drivers_.simulation) true_pose = drivers_.simulation->TrueBasePose();
  navigation::MapNode node = navigation::NodeFromPanorama(name_, panorama_.panorama(), panorama_.stitched().image,
                                                          odometry_at_start_, WallSecondsSinceEpoch(), true_pose,
                                                          thumbnail_width_px_);
  if (heading_at_start_) node.heading_rad = *heading_at_start_;
  navigation::StoreHomeAlv(node, alv_detectors_, alv_);
  try {
    map_.Modify([&](navigation::TopologicalMap& map) { map.AddNode(std::move(node), replace_); });
  } catch (const MapUnavailable& error) {
    throw GoalFailure("map_error", error.what());
  } catch (const std::invalid_argument& error) {
    throw GoalFailure("invalid_args", error.what());
  } catch (const std::exception& error) {
    throw GoalFailure("io_error", std::string("the map was not changed: ") + error.what());
  }
  result_ = panorama_.Result();
  result_["node"] = name_;
  result_["map"] = map_.path().string();
  return false;
}

}  // namespace robotd
