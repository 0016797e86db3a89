#include "daemon/device_ownership.h"

namespace robotd {

bool DeviceOwnership::TryAcquire(const std::string& device, const std::string& owner) {
  std::lock_guard lock(mutex_);
  auto [it, inserted] = owners_.emplace(device, owner);
  return inserted || it->second == owner;
}

void DeviceOwnership::Release(const std::string& device, const std::string& owner) {
  std::lock_guard lock(mutex_);
  auto found = owners_.find(device);
  if (found != owners_.end() && found->second == owner) owners_.erase(found);
}

std::optional<std::string> DeviceOwnership::Owner(const std::string& device) const {
  std::lock_guard lock(mutex_);
  auto found = owners_.find(device);
  if (found == owners_.end()) return std::nullopt;
  return found->second;
}

}  // namespace robotd
