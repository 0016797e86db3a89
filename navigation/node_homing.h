#pragma once
// What ALV homing needs of a map node (thesis ch. 4): its home ALV, stored with the node when it
// was added (section "ALVH") and recomputed from the node's signature when the stored one was
// made with other options (another detector set, another elevation filter).
#include <optional>
#include <string>

#include "navigation/average_landmark_vector.h"
#include "navigation/topological_map.h"

namespace robotd::navigation {

constexpr uint32_t kHomeAlvSection = SectionTag("ALVH");

// The features ALV homing averages: the signature's features of `detectors` (e.g. "M": the
// thesis' MSER, ch. 4.3.2), or all of them for "".
PlaceSignature HomingFeatures(const PlaceSignature& signature, const std::string& detectors);

// Encodes the node's home ALV (features of `detectors`, the node's heading) as its ALVH section.
void StoreHomeAlv(MapNode& node, const std::string& detectors, const AlvOptions& options);

// The stored home ALV when it was made with these detectors and options, else one computed now
// from the node's signature and heading. A damaged section is ignored (recomputed).
HomeAlv HomeAlvOfNode(const MapNode& node, const std::string& detectors, const AlvOptions& options,
                      bool* was_stored = nullptr);

}  // namespace robotd::navigation

namespace robotd::navigation {

// The odometric approach from one node to the next: the robot stands at (about) `from`, and
// `yaw_rad` is its heading relative to `from`'s panorama (the visual compass of localization);
// turn by turn_rad, then drive distance_m to reach `to` by the nodes' pose hints. The hints share
// the odometry frame of the run that built the map; ALV homing corrects what they get wrong.
struct ApproachMove {
  double turn_rad = 0;
  double distance_m = 0;
};
ApproachMove ApproachBetween(const MapNode& from, const MapNode& to, double yaw_rad);

}  // namespace robotd::navigation
