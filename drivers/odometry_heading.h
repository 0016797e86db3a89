#pragma once
// Heading from the base's dead-reckoned yaw (P2OS odometry, or any Base). It drifts with wheel
// slip (skid steering slips most when turning), so it is the fallback when no compass is fitted;
// the thesis' ALV homing needs some world-fixed reference (ch. 4), and over the short legs
// between nodes odometric yaw serves. A magnetic compass would implement Heading directly.
#include <atomic>
#include <memory>

#include "core/clock.h"
#include "core/config_reader.h"
#include "drivers/base.h"
#include "drivers/heading.h"

namespace robotd::drivers {

struct OdometryHeadingOptions {
  double yaw_offset_rad = 0;  // added to the odometric yaw: the world heading the robot faced at Open
  Seconds max_age{1.0};       // older base state counts as no reading (SIPs come every 0.1 s)
  // Throws std::invalid_argument naming the field (core/options_check.h).
  void Check() const;
};

// Reads [heading] with driver = "odometry": yaw_offset_deg, max_age_s.
OdometryHeadingOptions ReadOdometryHeadingOptions(ConfigSection section);

class OdometryHeading final : public Heading {
 public:
  // `base` must outlive this (DriverSet declares the base before the heading, so it does).
  OdometryHeading(Base* base, OdometryHeadingOptions options, std::shared_ptr<Clock> clock);
  // The base is opened and closed by its owner; these only enable/disable readings.
  void Open() override;
  void Close() override;
  std::optional<double> YawRad() override;
  DeviceHealth Health() const override;

 private:
  Base* base_;
  OdometryHeadingOptions options_;
  std::shared_ptr<Clock> clock_;
  std::atomic<bool> open_{false};
};

}  // namespace robotd::drivers
