#pragma once
// The commands of navigation: `goto`, `localize`, `cancel`, `panorama`, `map.add_node`, `map.link`,
// `map.unlink`, `map.remove`, `map.list`, `map.show`, `map.render`, and, with the simulated
// drivers only, `sim.place` and `sim.pose` (docs/protocol.md). Long commands are navigator goals:
// their reply is "accepted" with a goal id, their progress and result come as "nav" events.
#include "daemon/command_registry.h"
#include "daemon/device_ownership.h"
#include "daemon/file_access.h"
#include "daemon/frame_mailbox.h"
#include "daemon/goto_task.h"
#include "daemon/localization_service.h"
#include "daemon/map_store.h"
#include "daemon/navigator.h"
#include "daemon/panorama_task.h"
#include "drivers/driver_set.h"

namespace robotd {

struct NavigationCommandsDeps {
  Navigator& navigator;
  MapStore& map;
  drivers::DriverSet& drivers;
  FrameMailbox& frames;  // the navigator's mailbox of the camera feed
  DeviceOwnership& ownership;
  LocalizationService& localization;
  PanoramaTaskOptions panorama;
  GotoOptions goto_options;
  std::filesystem::path data_dir;
  const FileAccess& files;  // where map.render may write
};

class NavigationCommands {
 public:
  explicit NavigationCommands(NavigationCommandsDeps deps) : deps_(std::move(deps)) {}
  void Register(CommandRegistry& registry);

 private:
  protocol::Json Accepted(uint64_t goal_id, const std::string& kind, const std::string& node) const;
  protocol::Json MapList() const;
  protocol::Json MapShow(const std::string& name) const;
  protocol::Json SimPlace(const protocol::Json& args);
  protocol::Json SimPose() const;
  NavigationCommandsDeps deps_;
};

}  // namespace robotd
