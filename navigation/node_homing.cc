#include "navigation/node_homing.h"

#include <cmath>

#include "core/binary_format.h"
#include "navigation/place_matching.h"
#include "perception/features/detect_features.h"

namespace robotd::navigation {

namespace {

bool SameOptions(const AlvOptions& a, const AlvOptions& b) {
  return a.filter == b.filter && a.band_half_width_rad == b.band_half_width_rad &&
         a.min_features == b.min_features && a.bearing_bin_rad == b.bearing_bin_rad;
}

}  // namespace

PlaceSignature HomingFeatures(const PlaceSignature& signature, const std::string& detectors) {
  if (detectors.empty()) return signature;
  return SelectDetectors(signature, perception::ParseDetectorCombination(detectors));
}

void StoreHomeAlv(MapNode& node, const std::string& detectors, const AlvOptions& options) {
  const HomeAlv home = MakeHomeAlv(HomingFeatures(node.signature, detectors), node.heading_rad, options);
  BinaryWriter writer;
  writer.PutString(detectors);
  writer.PutString(home.Encode());
  node.SetSection(kHomeAlvSection, writer.bytes());
}

HomeAlv HomeAlvOfNode(const MapNode& node, const std::string& detectors, const AlvOptions& options,
                      bool* was_stored) {
  if (was_stored) *was_stored = false;
  if (const NodeSection* section = node.FindSection(kHomeAlvSection)) {
    try {
      BinaryReader reader(section->bytes, "home ALV of node \"" + node.name + "\"");
      const std::string stored_detectors = reader.GetString();
      HomeAlv stored = HomeAlv::Decode(reader.GetString(), "home ALV of node \"" + node.name + "\"");
      if (stored_detectors == detectors && SameOptions(stored.options, options)) {
        if (was_stored) *was_stored = true;
        return stored;
      }
    } catch (const std::exception&) {
      // damaged: recomputed below
    }
  }
  return MakeHomeAlv(HomingFeatures(node.signature, detectors), node.heading_rad, options);
}

}  // namespace robotd::navigation

namespace robotd::navigation {

ApproachMove ApproachBetween(const MapNode& from, const MapNode& to, double yaw_rad) {
  const double heading = from.pose_hint.theta_rad + yaw_rad;  // the robot's, in the hints' frame
  const double dx = to.pose_hint.x_m - from.pose_hint.x_m, dy = to.pose_hint.y_m - from.pose_hint.y_m;
  ApproachMove move;
  move.distance_m = std::hypot(dx, dy);
  move.turn_rad = move.distance_m > 0 ? WrapAngle(std::atan2(dy, dx) - heading) : 0.0;
  return move;
}

}  // namespace robotd::navigation
