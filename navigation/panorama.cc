#include "navigation/panorama.h"

#include <stdexcept>

#include "core/thread_cpu_time.h"
#include "perception/features/detect_features.h"

namespace robotd::navigation {

void PanoramaOptions::Check() const {
  try {
    perception::ParseDetectorCombination(detectors);
    features.Check();
  } catch (const std::invalid_argument& error) {
    throw std::invalid_argument(std::string("PanoramaOptions.detectors/features: ") + error.what());
  }
  if (perception::ParseDetectorCombination(detectors).empty()) {
    throw std::invalid_argument("PanoramaOptions.detectors: no detector in \"" + detectors + "\"");
  }
  registration.Check();
  if (!(border_scales >= 0)) {
    throw std::invalid_argument("PanoramaOptions.border_scales: must be >= 0, got " +
                                std::to_string(border_scales));
  }
}

PanoramaBuilder::PanoramaBuilder(double focal_length_px, const SweepPlan& plan, PanoramaOptions options)
    : options_(std::move(options)),
      covered_from_rad_(plan.covered_from_rad),
      covered_to_rad_(plan.covered_to_rad) {
  options_.Check();
  if (!(focal_length_px > 0)) throw std::invalid_argument("PanoramaBuilder: focal length must be positive");
  detectors_ = perception::ParseDetectorCombination(options_.detectors);
  panorama_.focal_length_px = focal_length_px;
  panorama_.closes_circle = plan.closes_circle;
}

void PanoramaBuilder::AddShot(const PanoramaShot& shot) {
  PanoramaStageTimes times;
  double start = ThreadCpuMs();
  ProjectedShot projected = ProjectToCylinder(shot.image, panorama_.focal_length_px);
  double now = ThreadCpuMs();
  times.projection_ms = now - start;
  start = now;
  perception::FeatureSet features =
      DetectShotFeatures(projected, detectors_, options_.features, options_.border_scales);
  now = ThreadCpuMs();
  times.features_ms = now - start;
  start = now;
  if (!panorama_.shots.empty()) {
    const double reported_pan = shot.ptu.pan_rad - panorama_.shots.back().ptu.pan_rad;
    panorama_.registrations.push_back(RegisterShots(panorama_.projected.back(),
                                                    panorama_.shot_features.back(), projected, features,
                                                    reported_pan, options_.registration));
  }
  times.registration_ms = ThreadCpuMs() - start;
  panorama_.shots.push_back(shot);
  panorama_.projected.push_back(std::move(projected));
  panorama_.shot_features.push_back(std::move(features));
  panorama_.all_shots.projection_ms += times.projection_ms;
  panorama_.all_shots.features_ms += times.features_ms;
  panorama_.all_shots.registration_ms += times.registration_ms;
  last_shot_ = times;
}

Panorama PanoramaBuilder::Finish() {
  if (panorama_.shots.empty()) throw std::logic_error("PanoramaBuilder::Finish: no shots");
  const double start = ThreadCpuMs();
  const double f = panorama_.focal_length_px;
  panorama_.placements.assign(panorama_.shots.size(), {});
  panorama_.placements[0].bearing_rad = panorama_.shots[0].ptu.pan_rad;
  // point_in_b = point_in_a + (tx, ty): b's optical axis is tx / f further left (ch. 3.1 step 2)
  // and its rows ty lower.
  for (size_t i = 1; i < panorama_.shots.size(); ++i) {
    const ShotRegistration& registration = panorama_.registrations[i - 1];
    panorama_.placements[i].bearing_rad = panorama_.placements[i - 1].bearing_rad + registration.tx_px / f;
    panorama_.placements[i].offset_y_px = panorama_.placements[i - 1].offset_y_px - registration.ty_px;
  }
  panorama_.signature_placements = panorama_.placements;
  if (options_.bearings_from == BearingSource::kReportedPan) {
    // Every shot's rows keep their own horizon: the sweep holds the tilt.
    for (size_t i = 0; i < panorama_.shots.size(); ++i) {
      panorama_.signature_placements[i] = {panorama_.shots[i].ptu.pan_rad, 0};
    }
  }
  panorama_.signature =
      BuildPlaceSignature(panorama_.projected, panorama_.shot_features, panorama_.signature_placements,
                          options_.detectors, covered_from_rad_, covered_to_rad_, &panorama_.signature_stats);
  const double signature_ms = ThreadCpuMs() - start;
  panorama_.all_shots.signature_ms = signature_ms;
  panorama_.after_last_shot = last_shot_;
  panorama_.after_last_shot.signature_ms = signature_ms;
  return std::move(panorama_);
}

Panorama BuildPanorama(const std::vector<PanoramaShot>& shots, double focal_length_px, const SweepPlan& plan,
                       const PanoramaOptions& options) {
  PanoramaBuilder builder(focal_length_px, plan, options);
  for (const PanoramaShot& shot : shots) builder.AddShot(shot);
  return builder.Finish();
}

}  // namespace robotd::navigation
