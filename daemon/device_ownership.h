#pragma once
// Who may move a device right now. The navigator takes the pan-tilt unit and the base for the
// length of a goal; manual commands (robotctl ptu/base) are refused meanwhile, so a person at a
// terminal cannot fight the navigation loop for the motors.
#include <map>
#include <mutex>
#include <optional>
#include <string>

namespace robotd {

class DeviceOwnership {
 public:
  // Claims `device` for `owner`; false when someone else holds it.
  bool TryAcquire(const std::string& device, const std::string& owner);
  void Release(const std::string& device, const std::string& owner);
  std::optional<std::string> Owner(const std::string& device) const;

 private:
  mutable std::mutex mutex_;
  std::map<std::string, std::string> owners_;
};

// Holds a claim for a scope.
class DeviceClaim {
 public:
  DeviceClaim(DeviceOwnership& ownership, std::string device, std::string owner)
      : ownership_(ownership), device_(std::move(device)), owner_(std::move(owner)),
        held_(ownership_.TryAcquire(device_, owner_)) {}
  ~DeviceClaim() {
    if (held_) ownership_.Release(device_, owner_);
  }
  DeviceClaim(const DeviceClaim&) = delete;
  DeviceClaim& operator=(const DeviceClaim&) = delete;
  bool held() const { return held_; }

 private:
  DeviceOwnership& ownership_;
  std::string device_, owner_;
  bool held_;
};

}  // namespace robotd
