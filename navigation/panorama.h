#pragma once
// From the shots of a sweep to a place signature (thesis ch. 3.1): each shot is projected to the
// cylinder (eq. 3.1) and its features detected as soon as it arrives (AddShot, which a caller runs
// while the pan-tilt unit moves to the next shot); neighbours are registered (features, else
// Canny edges, else the reported pan); Finish() places the shots on the cylinder by chaining the
// registrations from the first shot's reported pan and builds the PlaceSignature. The stitched
// image for people is separate (panorama_stitching.h). Pure: no threads, no device access.
#include <string>
#include <vector>

#include "navigation/cylindrical_projection.h"
#include "navigation/panorama_acquisition.h"
#include "navigation/place_features.h"
#include "navigation/place_signature.h"
#include "navigation/shot_registration.h"
#include "perception/features/feature_options.h"

namespace robotd::navigation {

struct PanoramaOptions {
  // Detector combination of the place features (labels of perception::ParseDetectorCombination).
  // "M+HA+HE": the combination chosen for localization (thesis Table 3.1; issue 13).
  std::string detectors = "M+HA+HE";
  perception::FeatureOptions features;  // perception's defaults (thesis ch. 2.4)
  ShotRegistrationOptions registration;
  // Features closer to the edge of a projected shot than this many of their scales are dropped
  // (the black surround makes regions of its own; chosen).
  double border_scales = 1.5;
  void Check() const;
};

// CPU milliseconds per stage (the thread's CPU time: the machine is shared).
struct PanoramaStageTimes {
  double projection_ms = 0, features_ms = 0, registration_ms = 0, signature_ms = 0;
  double total_ms() const { return projection_ms + features_ms + registration_ms + signature_ms; }
};

struct Panorama {
  std::vector<PanoramaShot> shots;                    // as acquired
  std::vector<ProjectedShot> projected;               // one per shot
  std::vector<perception::FeatureSet> shot_features;  // in each projected shot's pixels
  std::vector<ShotRegistration> registrations;        // registrations[i]: shot i+1 against shot i
  std::vector<ShotPlacement> placements;              // on the cylinder
  PlaceSignature signature;
  PlaceSignatureStats signature_stats;
  double focal_length_px = 0;
  bool closes_circle = false;
  PanoramaStageTimes all_shots;        // every stage over the whole panorama
  PanoramaStageTimes after_last_shot;  // what remains once the last shot is in (AddShot + Finish)
};

class PanoramaBuilder {
 public:
  // `plan` is the sweep's (for the covered sector); `focal_length_px` the camera's.
  PanoramaBuilder(double focal_length_px, const SweepPlan& plan, PanoramaOptions options = {});
  // Projects the shot, detects its features, registers it against the previous shot.
  void AddShot(const PanoramaShot& shot);
  // Places the shots and builds the signature. Throws std::logic_error without shots.
  Panorama Finish();
  int shots_added() const { return static_cast<int>(panorama_.shots.size()); }

 private:
  PanoramaOptions options_;
  std::vector<perception::DetectorKind> detectors_;
  Panorama panorama_;
  double covered_from_rad_, covered_to_rad_;
  PanoramaStageTimes last_shot_;
};

// All of it at once, for shots already taken.
Panorama BuildPanorama(const std::vector<PanoramaShot>& shots, double focal_length_px, const SweepPlan& plan,
                       const PanoramaOptions& options = {});

}  // namespace robotd::navigation
