// Panoramas in the simulated square room: neighbouring shots register to the true pan, the
// features of a marker poster come out at its true bearing and elevation, and every stage is timed.
#include "navigation/panorama.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "core/statistics.h"
#include "tests/drivers/support/sim_test_support.h"
#include "tools/panorama/sim_rig.h"

namespace robotd::navigation {
namespace panorama_test {

constexpr double kDeg = M_PI / 180;

// The square room with a marker poster on the south wall: a 0.7 m dark square with a bright
// 0.175 m square in its centre at (2.25, 0.01) and 1.25 m high.
std::shared_ptr<const drivers::sim::World> RoomWithMarker() {
  static const auto world = [] {
    drivers::sim::World room = drivers::sim::LoadWorld(std::filesystem::path(ROBOTD_SOURCE_DIR) / "config" /
                                                       "worlds" / "square_room.toml");
    const int marker = room.AddTexture(drivers::sim::fakes::MarkerTexture("marker", 256, 64));
    drivers::sim::fakes::AddPoster(room, marker, {2.6, 0.01}, {1.9, 0.01}, 0.9, 1.6);
    return std::make_shared<const drivers::sim::World>(std::move(room));
  }();
  return world;
}
const cv::Point3d kMarkerCentre(2.25, 0.01, 1.25);
const double kMarkerHalfSide = 0.0875;  // 64 of 256 texels of the 0.7 m poster

struct SimSweep {
  std::vector<PanoramaShot> shots;
  SweepPlan plan;
  drivers::sim::CameraMount mount;
  drivers::Pose2D pose;
};

// A sweep at (2.0, 1.7) facing east, with the optical centre on the pan axis (no parallax between
// shots, as ch. 3.1 asks of the rig) unless `parallax`.
SimSweep Acquire(bool parallax) {
  tools::panorama::SimRigOptions options;
  options.simulation.start_pose = {2.0, 1.7, 0.0};
  if (!parallax) options.simulation.mount.optical_forward_m = 0;
  tools::panorama::SimRig rig(RoomWithMarker(), options);
  PanoramaAcquisition acquisition(rig.pan_tilt(), rig.frames(), rig.clock(), 772.5, 640);
  while (acquisition.Step()) {
  }
  return {acquisition.shots(), acquisition.plan(), options.simulation.mount, options.simulation.start_pose};
}

const SimSweep& Centred() {
  static const SimSweep run = Acquire(false);
  return run;
}

PanoramaOptions Options(const std::string& detectors) {
  PanoramaOptions options;
  options.detectors = detectors;
  return options;
}

// Pairs of features within a pixel, 10% of scale and 0.3 of descriptor distance of each other.
int Twins(const PlaceSignature& signature) {
  int twins = 0;
  const double px = 1.0 / 772.5;
  for (size_t i = 0; i < signature.size(); ++i) {
    for (size_t j = i + 1; j < signature.size(); ++j) {
      const PlaceFeature& a = signature.features[i];
      const PlaceFeature& b = signature.features[j];
      if (std::abs(WrapAngle(a.bearing_rad - b.bearing_rad)) < px &&
          std::abs(a.elevation_rad - b.elevation_rad) < px &&
          std::abs(a.scale_px - b.scale_px) < 0.1 * a.scale_px &&
          cv::norm(signature.descriptors.row(static_cast<int>(i)),
                   signature.descriptors.row(static_cast<int>(j))) < 0.3) {
        ++twins;
      }
    }
  }
  return twins;
}

TEST(Panorama, NeighboursRegisterToTheTruePan) {
  const SimSweep& run = Centred();
  const Panorama panorama = BuildPanorama(run.shots, 772.5, run.plan, Options("HE"));
  ASSERT_EQ(panorama.registrations.size(), 11u);
  std::vector<double> errors_deg;
  int by_features = 0, by_edges = 0;
  for (size_t i = 0; i < panorama.registrations.size(); ++i) {
    const ShotRegistration& r = panorama.registrations[i];
    if (r.method == RegistrationMethod::kPanTilt) continue;  // the reported pan is the truth here
    // The simulated unit reports its true position once settled.
    const double truth = run.shots[i + 1].ptu.pan_rad - run.shots[i].ptu.pan_rad;
    errors_deg.push_back(std::abs(r.pan_rad(772.5) - truth) / kDeg);
    (r.method == RegistrationMethod::kFeatures ? by_features : by_edges)++;
    EXPECT_LT(std::abs(r.ty_px), 1) << "pair " << i;
  }
  // Plain plaster walls leave a few pairs to the reported pan; most register from the images.
  EXPECT_GE(by_features, 5);
  EXPECT_GE(by_features + by_edges, 8);
  EXPECT_LE(Median(errors_deg), 0.2);
  EXPECT_LE(*std::max_element(errors_deg.begin(), errors_deg.end()), 0.5);
}

// Bearing and elevation of a world point seen from the pan axis at the optical centre's height.
cv::Point2d Direction(const SimSweep& run, cv::Point3d point) {
  const drivers::sim::CameraMount& mount = run.mount;
  const double c = std::cos(run.pose.theta_rad), s = std::sin(run.pose.theta_rad);
  const cv::Point3d axis(run.pose.x_m + mount.axes_m.x * c - mount.axes_m.y * s,
                         run.pose.y_m + mount.axes_m.x * s + mount.axes_m.y * c,
                         mount.axes_m.z + mount.optical_up_m);
  const cv::Point3d to = point - axis;
  return {WrapAngle(std::atan2(to.y, to.x) - run.pose.theta_rad), std::atan2(to.z, std::hypot(to.x, to.y))};
}

TEST(Panorama, TheMarkerIsAtItsTrueBearingAndElevation) {
  const SimSweep& run = Centred();
  const Panorama panorama = BuildPanorama(run.shots, 772.5, run.plan, Options("HE"));
  const cv::Point2d direction = Direction(run, kMarkerCentre);
  const double bearing = direction.x, elevation = direction.y;
  ASSERT_NEAR(bearing / kDeg, -84.9, 0.5);  // between shots 3 and 4: the overlap is exercised
  // The marker's blob: the largest Hessian region within 1 deg of the marker's direction.
  const PlaceFeature* best = nullptr;
  for (const PlaceFeature& feature : panorama.signature.features) {
    if (std::abs(WrapAngle(feature.bearing_rad - bearing)) < 1 * kDeg &&
        std::abs(feature.elevation_rad - elevation) < 1 * kDeg &&
        (best == nullptr || feature.scale_px > best->scale_px)) {
      best = &feature;
    }
  }
  ASSERT_NE(best, nullptr);
  EXPECT_GT(best->scale_px, 10);  // the 0.175 m square, not a speck of noise
  EXPECT_NEAR(best->bearing_rad / kDeg, bearing / kDeg, 0.25);
  EXPECT_NEAR(best->elevation_rad / kDeg, elevation / kDeg, 0.25);
}

TEST(Panorama, TheMarkerCornersAreAtTheirTrueBearingsAndElevations) {
  const SimSweep& run = Centred();
  const Panorama panorama = BuildPanorama(run.shots, 772.5, run.plan, Options("HA"));
  for (double dx : {-kMarkerHalfSide, kMarkerHalfSide}) {
    for (double dz : {-kMarkerHalfSide, kMarkerHalfSide}) {
      const cv::Point2d corner = Direction(run, kMarkerCentre + cv::Point3d(dx, 0, dz));
      // The nearest Harris region to the corner's direction.
      double nearest = 1e9;
      const PlaceFeature* best = nullptr;
      for (const PlaceFeature& feature : panorama.signature.features) {
        const double distance =
            std::hypot(WrapAngle(feature.bearing_rad - corner.x), feature.elevation_rad - corner.y);
        if (distance < nearest) nearest = distance, best = &feature;
      }
      ASSERT_NE(best, nullptr);
      EXPECT_NEAR(best->bearing_rad / kDeg, corner.x / kDeg, 0.3) << "corner " << dx << ", " << dz;
      EXPECT_NEAR(best->elevation_rad / kDeg, corner.y / kDeg, 0.3) << "corner " << dx << ", " << dz;
    }
  }
}

TEST(Panorama, TheSignatureCoversTheCircleWithoutDuplicates) {
  const SimSweep& run = Centred();
  const Panorama panorama = BuildPanorama(run.shots, 772.5, run.plan, Options("HE"));
  const PlaceSignature& signature = panorama.signature;
  EXPECT_GT(signature.size(), 300u);
  EXPECT_EQ(signature.descriptors.rows, static_cast<int>(signature.size()));
  EXPECT_EQ(signature.detectors, "HE");
  EXPECT_DOUBLE_EQ(signature.covered_from_rad, -M_PI);
  EXPECT_GT(panorama.signature_stats.duplicates_dropped, 0);
  // Bearings fill all sides of the room.
  int quadrants[4] = {0, 0, 0, 0};
  for (const PlaceFeature& feature : signature.features) {
    ++quadrants[std::clamp(static_cast<int>((feature.bearing_rad + M_PI) / (M_PI / 2)), 0, 3)];
  }
  for (int q : quadrants) EXPECT_GT(q, 20);
  // No region twice. Two shots' views of one region lie within a pixel of each other with the same
  // scale and a like descriptor; count such pairs in the signature and among all the shots'
  // features placed on the cylinder (what the signature would hold without the ownership rule).
  PlaceSignature everything;
  std::vector<ProjectedShot> one(1);
  for (size_t i = 0; i < panorama.projected.size(); ++i) {
    one[0] = panorama.projected[i];
    const PlaceSignature part =
        BuildPlaceSignature(one, {panorama.shot_features[i]}, {panorama.placements[i]}, "HE", -M_PI, M_PI);
    everything.features.insert(everything.features.end(), part.features.begin(), part.features.end());
    everything.descriptors.push_back(part.descriptors);
  }
  EXPECT_EQ(everything.size(), signature.size() + panorama.signature_stats.duplicates_dropped);
  const int twins = Twins(signature), twins_without_rule = Twins(everything);
  EXPECT_GT(twins_without_rule, 100);
  EXPECT_LE(twins, twins_without_rule / 20);
  EXPECT_GT(panorama.all_shots.features_ms, 0);
  EXPECT_GT(panorama.after_last_shot.total_ms(), 0);
  EXPECT_LT(panorama.after_last_shot.total_ms(), panorama.all_shots.total_ms());
}

// The marker blob's bearing error (deg): the largest Hessian region within 3 deg of its direction.
double MarkerBearingError(const SimSweep& run, const Panorama& panorama) {
  const cv::Point2d marker = Direction(run, kMarkerCentre);
  const PlaceFeature* best = nullptr;
  for (const PlaceFeature& feature : panorama.signature.features) {
    if (std::abs(WrapAngle(feature.bearing_rad - marker.x)) < 3 * kDeg &&
        std::abs(feature.elevation_rad - marker.y) < 1 * kDeg &&
        (best == nullptr || feature.scale_px > best->scale_px)) {
      best = &feature;
    }
  }
  return best == nullptr ? 1e9 : std::abs(WrapAngle(best->bearing_rad - marker.x)) / kDeg;
}

TEST(Panorama, WithParallaxTheReportedPansKeepBearingsTrueWhereTheRegistrationChainDrifts) {
  // The simulated mount puts the optical centre 4 cm in front of the pan axis: each registration
  // then overstates the pan by the parallax of the overlap (about 0.6 deg at 2 m).
  static const SimSweep run = Acquire(true);
  PanoramaOptions options = Options("HE");
  const double from_pans = MarkerBearingError(run, BuildPanorama(run.shots, 772.5, run.plan, options));
  options.bearings_from = BearingSource::kRegistration;
  const double from_chain = MarkerBearingError(run, BuildPanorama(run.shots, 772.5, run.plan, options));
  EXPECT_LT(from_pans, 0.5);   // the marker's own parallax in its shot, r / D sin(12.7 deg) = 0.3 deg
  EXPECT_GT(from_chain, 0.8);  // three pairs of drift from the first shot
}

TEST(Panorama, OptionsAreChecked) {
  PanoramaOptions options;
  options.detectors = "M+XX";
  EXPECT_THROW(PanoramaBuilder(772.5, SweepPlan{}, options), std::invalid_argument);
  EXPECT_THROW(PanoramaBuilder(772.5, SweepPlan{}, PanoramaOptions{}).Finish(), std::logic_error);
}

}  // namespace panorama_test
}  // namespace robotd::navigation
