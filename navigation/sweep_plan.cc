#include "navigation/sweep_plan.h"

#include <cmath>
#include <sstream>
#include <stdexcept>

#include "navigation/place_signature.h"

namespace robotd::navigation {

void SweepPlanOptions::Check() const {
  if (!(overlap_fraction >= 0 && overlap_fraction < 0.9)) {
    std::ostringstream message;
    message << "SweepPlanOptions.overlap_fraction: must be in [0, 0.9), got " << overlap_fraction;
    throw std::invalid_argument(message.str());
  }
  if (!(std::abs(tilt_rad) < M_PI / 2)) {
    std::ostringstream message;
    message << "SweepPlanOptions.tilt_rad: must be in (-pi/2, pi/2), got " << tilt_rad;
    throw std::invalid_argument(message.str());
  }
}

double HorizontalFieldOfView(double focal_length_px, int width_px) {
  return 2 * std::atan(width_px / (2 * focal_length_px));
}

SweepPlan PlanSweep(double focal_length_px, int width_px, const drivers::PanTiltLimits& limits,
                    const SweepPlanOptions& options) {
  options.Check();
  if (!(focal_length_px > 0)) {
    throw std::invalid_argument("PlanSweep: focal length must be positive (calibrate the camera), got " +
                                std::to_string(focal_length_px));
  }
  if (width_px <= 0) throw std::invalid_argument("PlanSweep: image width must be positive");
  if (!(limits.pan_min_rad <= limits.pan_max_rad)) {
    throw std::invalid_argument("PlanSweep: pan limits have min > max");
  }
  if (!(limits.tilt_min_rad <= options.tilt_rad && options.tilt_rad <= limits.tilt_max_rad)) {
    throw std::invalid_argument("PlanSweep: tilt " + std::to_string(options.tilt_rad) +
                                " rad is outside the unit's tilt limits");
  }
  SweepPlan plan;
  plan.tilt_rad = options.tilt_rad;
  plan.field_of_view_rad = HorizontalFieldOfView(focal_length_px, width_px);
  const double fov = plan.field_of_view_rad;
  const double max_step = fov * (1 - options.overlap_fraction);
  const double range = limits.pan_max_rad - limits.pan_min_rad;

  // A closed circle of n evenly spaced shots needs n >= 2 pi / max_step and (n - 1) 2 pi / n of pan.
  const int circle_shots = static_cast<int>(std::ceil(2 * M_PI / max_step - 1e-9));
  const double circle_span = (circle_shots - 1) * 2 * M_PI / circle_shots;
  double first = limits.pan_min_rad;
  double span = range;
  int shots = 1;
  if (circle_shots >= 2 && circle_span <= range) {
    shots = circle_shots;
    span = circle_span;
    first = 0.5 * (limits.pan_min_rad + limits.pan_max_rad) - 0.5 * span;
  } else if (range > 0) {
    shots = static_cast<int>(std::ceil(range / max_step - 1e-9)) + 1;
  } else {
    span = 0;
  }
  plan.step_rad = shots > 1 ? span / (shots - 1) : 0;
  for (int i = 0; i < shots; ++i) plan.pan_rad.push_back(first + i * plan.step_rad);

  // The gap across the back, between the last shot's left edge and the first shot's right edge.
  const double back_gap = 2 * M_PI - span - fov;
  plan.closes_circle = back_gap <= 0;
  if (plan.closes_circle) {
    plan.covered_from_rad = -M_PI;
    plan.covered_to_rad = M_PI;
  } else {
    plan.covered_from_rad = WrapAngle(first - fov / 2);
    plan.covered_to_rad = WrapAngle(first + span + fov / 2);
    plan.uncovered_from_rad = plan.covered_to_rad;
    plan.uncovered_to_rad = plan.covered_from_rad;
    plan.uncovered_rad = back_gap;
  }
  return plan;
}

}  // namespace robotd::navigation
