#pragma once
// The programs the end-to-end tests start, from this build tree.
#include <string>

namespace robotd::test_support {

inline const std::string kRobotd = std::string(ROBOTD_BINARY_DIR) + "/daemon/robotd";
inline const std::string kRobotctl = std::string(ROBOTD_BINARY_DIR) + "/tools/robotctl";
inline const std::string kDeviceSim = std::string(ROBOTD_BINARY_DIR) + "/tools/device_sim/robotd-device-sim";

}  // namespace robotd::test_support
