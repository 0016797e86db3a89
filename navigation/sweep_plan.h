#pragma once
// Where the pan-tilt unit points for the shots of one panorama (thesis ch. 3.1): from one pan limit
// to the other, neighbouring shots overlapping by a fraction of the field of view, the circle
// closed when the lens and the limits allow it, and the sector no shot sees reported when not.
#include <vector>

#include "drivers/pan_tilt.h"

namespace robotd::navigation {

struct SweepPlanOptions {
  // Share of a shot's horizontal field of view that its neighbour sees too. 30%: enough shared
  // area for feature matching (ch. 3.1 step 2) with an 11-12 shot circle at 45 degrees.
  double overlap_fraction = 0.3;
  double tilt_rad = 0;  // tilt of every shot; 0 keeps the optical axis on the horizon (eq. 3.1 assumes it)
  void Check() const;
};

struct SweepPlan {
  std::vector<double> pan_rad;  // the shots in acquisition order, from pan_min towards pan_max
  double tilt_rad = 0;
  double field_of_view_rad = 0;  // horizontal, of one shot
  double step_rad = 0;           // pan between neighbouring shots (0 with a single shot)
  // True when the shots see every bearing: the sector between the last and the first shot (across
  // the back of the robot) is narrower than one field of view.
  bool closes_circle = false;
  // The sector of bearings (counter-clockwise from `uncovered_from_rad` to `uncovered_to_rad`,
  // both wrapped to (-pi, pi]) that no shot sees; both 0 when the circle closes.
  double uncovered_from_rad = 0, uncovered_to_rad = 0;
  double uncovered_rad = 0;  // its width
  // The sector the shots do see, as PlaceSignature::covered_from_rad/covered_to_rad.
  double covered_from_rad = 0, covered_to_rad = 0;
};

// Horizontal field of view of a pinhole camera: 2 atan(width / 2f).
double HorizontalFieldOfView(double focal_length_px, int width_px);

// Plans the sweep. When the limits allow more than a closed circle, the shots are spread evenly
// over just enough pan for one (centred between the limits); otherwise they span the limits
// evenly with at most the overlap's step. Throws std::invalid_argument for a bad focal length,
// width, limits (min > max) or options.
SweepPlan PlanSweep(double focal_length_px, int width_px, const drivers::PanTiltLimits& limits,
                    const SweepPlanOptions& options = {});

}  // namespace robotd::navigation
