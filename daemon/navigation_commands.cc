#include "daemon/navigation_commands.h"

#include <cmath>

#include "core/logging.h"
#include "core/units.h"
#include "daemon/goto_task.h"
#include "drivers/sim/simulation.h"
#include "navigation/map_path.h"
#include "navigation/map_render.h"

namespace robotd {

using protocol::CommandError;
using protocol::Json;

namespace {


CommandError ToCommandError(const GoalError& error) {
  return CommandError(error.reason() == GoalError::Reason::kBusy ? protocol::kBusy : protocol::kNotFound,
                      error.what());
}


void RequireName(const Json& args, const char* key) {
  if (args[key].get<std::string>().empty()) {
    throw CommandError(protocol::kInvalidArgs, std::string("\"") + key + "\" is empty");
  }
}

}  // namespace

Json NavigationCommands::Accepted(uint64_t goal_id, const std::string& kind, const std::string& node) const {
  Json reply{{"goal_id", goal_id}, {"kind", kind}, {"state", "accepted"}};
  if (!node.empty()) reply["node"] = node;
  return reply;
}

Json NavigationCommands::MapList() const {
  Json list = deps_.map.Read([&](const navigation::TopologicalMap& map) {
    Json nodes = Json::array();
    for (const navigation::MapNode& node : map.nodes()) {
      Json entry{{"name", node.name}, {"features", node.signature.size()}, {"pose_hint", PoseJson(node.pose_hint)}};
      if (node.true_pose) entry["true_pose"] = PoseJson(*node.true_pose);
      nodes.push_back(entry);
    }
    Json edges = Json::array();
    for (const navigation::MapEdge& edge : map.edges()) {
      Json entry{{"from", edge.from}, {"to", edge.to}, {"traversable", edge.traversable},
                 {"length_m", navigation::EdgeLength(map, edge)}};
      entry["measured"] = edge.length_m.has_value();
      edges.push_back(entry);
    }
    Json damage = Json::array();
    for (const navigation::MapDamage& d : map.damage()) damage.push_back({{"node", d.node}, {"reason", d.reason}});
    Json result{{"map", deps_.map.path().string()}, {"nodes", nodes}, {"edges", edges}};
    if (!damage.empty()) result["damage"] = damage;
    return result;
  });
  // Outside Read: load_error() takes the store's lock too.
  if (auto error = deps_.map.load_error()) list["load_error"] = *error;
  return list;
}

Json NavigationCommands::MapShow(const std::string& name) const {
  return deps_.map.Read([&](const navigation::TopologicalMap& map) {
    const navigation::MapNode* node = map.Find(name);
    if (node == nullptr) throw CommandError(protocol::kNotFound, "the map has no node \"" + name + "\"");
    Json neighbours = Json::array();
    for (const navigation::MapEdge& edge : map.edges()) {
      if (edge.from != name && edge.to != name) continue;
      neighbours.push_back({{"node", edge.from == name ? edge.to : edge.from},
                            {"traversable", edge.traversable},
                            {"length_m", navigation::EdgeLength(map, edge)}});
    }
    std::map<std::string, int> per_detector;
    for (const navigation::PlaceFeature& feature : node->signature.features) {
      ++per_detector[std::string(perception::DetectorLabel(feature.detector))];
    }
    Json result{{"name", node->name},
                {"features", node->signature.size()},
                {"features_per_detector", per_detector},
                {"detectors", node->signature.detectors},
                {"heading_deg", node->heading_rad / kDegree},
                {"capture_time_s", node->capture_time_s},
                {"pose_hint", PoseJson(node->pose_hint)},
                {"thumbnail_bytes", node->thumbnail.size()},
                {"neighbours", neighbours}};
    if (node->true_pose) result["true_pose"] = PoseJson(*node->true_pose);
    return result;
  });
}

Json NavigationCommands::SimPlace(const Json& args) {
  drivers::sim::Simulation& sim = *deps_.drivers.simulation;
  drivers::Pose2D pose;
  if (args.contains("spot")) {
    if (args.contains("x_m") || args.contains("y_m") || args.contains("theta_deg")) {
      throw CommandError(protocol::kInvalidArgs, "give either \"spot\" or x_m/y_m/theta_deg, not both");
    }
    const std::string spot = args["spot"].get<std::string>();
    const drivers::sim::Spot* found = sim.world().FindSpot(spot);
    if (found == nullptr) {
      std::string names;
      for (const auto& s : sim.world().spots) names += (names.empty() ? "" : ", ") + s.name;
      throw CommandError(protocol::kNotFound,
                         "no spot \"" + spot + "\" in world \"" + sim.world().name + "\" (spots: " + names + ")");
    }
    pose = found->pose;
  } else {
    if (!args.contains("x_m") || !args.contains("y_m")) {
      throw CommandError(protocol::kInvalidArgs, "give \"spot\", or \"x_m\" and \"y_m\" (and optionally theta_deg)");
    }
    pose.x_m = args["x_m"].get<double>();
    pose.y_m = args["y_m"].get<double>();
    pose.theta_rad = args.value("theta_deg", 0.0) * kDegree;
    if (!std::isfinite(pose.x_m) || !std::isfinite(pose.y_m) || !std::isfinite(pose.theta_rad)) {
      throw CommandError(protocol::kInvalidArgs, "the pose must be finite");
    }
  }
  // Teleporting the robot under a running goal would make nonsense of it.
  if (deps_.navigator.Busy()) throw CommandError(protocol::kBusy, "a goal is running; cancel it first");
  DeviceClaim claim(deps_.ownership, "base", "sim.place");
  if (!claim.held()) {
    throw CommandError(protocol::kBusy, "the base is owned by " + deps_.ownership.Owner("base").value_or("?"));
  }
  sim.PlaceBase(pose);
  // A teleported robot's odometry would otherwise still say where it was: maps built by placing
  // the robot get pose hints where the nodes are, as a robot that drove there would.
  if (args.value("odometry", true)) sim.SetOdometry(pose);
  Logger("sim")->info("robot placed at x {:.2f} m, y {:.2f} m, theta {:.1f} deg", pose.x_m, pose.y_m,
                      pose.theta_rad / kDegree);
  return PoseJson(sim.TrueBasePose());
}

Json NavigationCommands::SimPose() const { return PoseJson(deps_.drivers.simulation->TrueBasePose()); }

void NavigationCommands::Register(CommandRegistry& registry) {
  registry.Register("goto", "drive to a map node; progress comes as \"nav\" events on this connection",
                    {{"node", ArgType::kString, true, "name of the destination node"}},
                    [this](const CommandContext& context, const Json& args) {
                      RequireName(args, "node");
                      const std::string node = args["node"].get<std::string>();
                      try {
                        const uint64_t id = deps_.navigator.Submit(
                            "goto", node, context.client_id,
                            [this, node] {
                              return std::make_unique<GotoTask>(node, deps_.goto_options, deps_.panorama, deps_.drivers,
                                                                deps_.frames, deps_.map, deps_.localization);
                            });
                        return Accepted(id, "goto", node);
                      } catch (const GoalError& error) {
                        throw ToCommandError(error);
                      }
                    });
  registry.Register("localize",
                    "which map node the robot is at (panorama, or one view with single: true); the result "
                    "comes as a \"nav\" event",
                    {{"single", ArgType::kBool, false, "one camera view instead of a panorama (thesis 3.4.2)"}},
                    [this](const CommandContext& context, const Json& args) {
                      const bool single = args.value("single", false);
                      try {
                        const uint64_t id = deps_.navigator.Submit("localize", "", context.client_id, [this, single] {
                          return std::make_unique<LocalizeTask>(single, deps_.panorama, deps_.drivers, deps_.frames,
                                                                deps_.map, deps_.localization);
                        });
                        return Accepted(id, "localize", "");
                      } catch (const GoalError& error) {
                        throw ToCommandError(error);
                      }
                    });
  registry.Register("cancel", "cancel a running goal (goto, localize, panorama, map.add_node)",
                    {{"goal_id", ArgType::kInteger, true, "id from the goal's reply"}},
                    [this](const CommandContext&, const Json& args) {
                      const int64_t goal = args["goal_id"].get<int64_t>();
                      if (goal <= 0) throw CommandError(protocol::kNotFound, "no goal " + std::to_string(goal));
                      try {
                        deps_.navigator.Cancel(static_cast<uint64_t>(goal));
                      } catch (const GoalError& error) {
                        throw ToCommandError(error);
                      }
                      return Json{{"goal_id", goal}, {"cancel_requested", true}};
                    }, CommandAccess::kStop);
  registry.Register(
      "panorama", "sweep the pan-tilt unit and stitch a panorama here; the result comes as a \"nav\" event", {},
      [this](const CommandContext& context, const Json&) {
        try {
          const uint64_t id = deps_.navigator.Submit("panorama", "", context.client_id, [this] {
            return std::make_unique<PanoramaTask>(deps_.panorama, deps_.drivers, deps_.frames);
          });
          return Accepted(id, "panorama", "");
        } catch (const GoalError& error) {
          throw ToCommandError(error);
        }
      });
  registry.Register(
      "map.add_node", "take a panorama here and store it as a map node (a goal, like panorama)",
      {{"name", ArgType::kString, true, "name of the new node"},
       {"replace", ArgType::kBool, false, "replace a node of that name (keeps its edges)"}},
      [this](const CommandContext& context, const Json& args) {
        RequireName(args, "name");
        const std::string name = args["name"].get<std::string>();
        const bool replace = args.value("replace", false);
        if (!replace && deps_.map.Read([&](const navigation::TopologicalMap& m) { return m.Find(name) != nullptr; })) {
          throw CommandError(protocol::kInvalidArgs, "the map already has a node \"" + name + "\" (replace: true)");
        }
        try {
          const uint64_t id = deps_.navigator.Submit("map.add_node", name, context.client_id, [this, name, replace] {
            return std::make_unique<AddNodeTask>(name, replace, deps_.panorama, deps_.drivers, deps_.frames, deps_.map,
                                                 deps_.goto_options.homing_detectors, deps_.goto_options.homing.alv);
          });
          return Accepted(id, "map.add_node", name);
        } catch (const GoalError& error) {
          throw ToCommandError(error);
        }
      });
  auto modify = [this](const std::function<void(navigation::TopologicalMap&)>& change) {
    try {
      deps_.map.Modify(change);
    } catch (const CommandError&) {
      throw;
    } catch (const MapUnavailable& error) {
      throw CommandError(protocol::kNotAllowed, error.what());
    } catch (const std::invalid_argument& error) {
      throw CommandError(protocol::kInvalidArgs, error.what());
    } catch (const std::exception& error) {
      throw CommandError(protocol::kInternal, std::string("the map was not changed: ") + error.what());
    }
  };
  registry.Register("map.link", "link two nodes the robot can travel between",
                    {{"from", ArgType::kString, true, "node"},
                     {"to", ArgType::kString, true, "node"},
                     {"length_m", ArgType::kNumber, false, "measured length; default: the pose hints' distance"}},
                    [modify](const CommandContext&, const Json& args) {
                      const std::string from = args["from"].get<std::string>(), to = args["to"].get<std::string>();
                      std::optional<double> length;
                      if (args.contains("length_m")) length = args["length_m"].get<double>();
                      Json result;
                      modify([&](navigation::TopologicalMap& map) {
                        if (!map.Find(from)) throw CommandError(protocol::kNotFound, "no node \"" + from + "\"");
                        if (!map.Find(to)) throw CommandError(protocol::kNotFound, "no node \"" + to + "\"");
                        map.Link(from, to, length);
                        result = {{"from", from}, {"to", to},
                                  {"length_m", navigation::EdgeLength(map, *map.FindEdge(from, to))}};
                      });
                      return result;
                    });
  registry.Register("map.unlink", "remove the link between two nodes",
                    {{"from", ArgType::kString, true, "node"}, {"to", ArgType::kString, true, "node"}},
                    [modify](const CommandContext&, const Json& args) {
                      const std::string from = args["from"].get<std::string>(), to = args["to"].get<std::string>();
                      modify([&](navigation::TopologicalMap& map) {
                        if (!map.Unlink(from, to)) {
                          throw CommandError(protocol::kNotFound, "no link between \"" + from + "\" and \"" + to + "\"");
                        }
                      });
                      return Json{{"from", from}, {"to", to}, {"unlinked", true}};
                    });
  registry.Register("map.remove", "remove a node and its links", {{"name", ArgType::kString, true, "node"}},
                    [modify](const CommandContext&, const Json& args) {
                      const std::string name = args["name"].get<std::string>();
                      modify([&](navigation::TopologicalMap& map) {
                        if (!map.Remove(name)) throw CommandError(protocol::kNotFound, "no node \"" + name + "\"");
                      });
                      return Json{{"name", name}, {"removed", true}};
                    });
  registry.Register("map.list", "the map's nodes and edges", {},
                    [this](const CommandContext&, const Json&) { return MapList(); }, CommandAccess::kRead);
  registry.Register("map.show", "one node: features, heading, pose hint, neighbours",
                    {{"name", ArgType::kString, true, "node"}},
                    [this](const CommandContext&, const Json& args) { return MapShow(args["name"].get<std::string>()); }, CommandAccess::kRead);
  registry.Register(
      "map.render", "draw the map (nodes by pose hint, thumbnails, edges) as a PNG",
      {{"path", ArgType::kString, false, "PNG to write, inside data_dir or daemon.file_dirs; default <data_dir>/map.png"}},
      [this](const CommandContext&, const Json& args) {
        const std::filesystem::path path =
            args.contains("path") ? deps_.files.Resolve(args["path"].get<std::string>()) : deps_.data_dir / "map.png";
        if (path.extension() != ".png") throw CommandError(protocol::kInvalidArgs, "the path must end in .png");
        try {
          deps_.map.Read([&](const navigation::TopologicalMap& map) { navigation::WriteMapPng(map, path); return 0; });
        } catch (const std::exception& error) {
          throw CommandError(protocol::kInvalidArgs, error.what());
        }
        return Json{{"path", path.string()}};
      });

  auto require_sim = [this](const char* command) {
    if (!deps_.drivers.simulation) {
      throw CommandError(protocol::kNotAllowed,
                         std::string(command) + " needs the simulated drivers (this daemon drives real hardware)");
    }
  };
  registry.Register("sim.place", "simulator only: put the robot at a named spot or a pose (stops it)",
                    {{"spot", ArgType::kString, false, "a spot of the world file"},
                     {"x_m", ArgType::kNumber, false, "x, metres"},
                     {"y_m", ArgType::kNumber, false, "y, metres"},
                     {"theta_deg", ArgType::kNumber, false, "heading, degrees counter-clockwise from +x"},
                     {"odometry", ArgType::kBool, false, "also set the odometry to the pose (default true)"}},
                    [this, require_sim](const CommandContext&, const Json& args) {
                      require_sim("sim.place");
                      return SimPlace(args);
                    });
  registry.Register("sim.pose", "simulator only: the robot's true pose", {},
                    [this, require_sim](const CommandContext&, const Json&) {
                      require_sim("sim.pose");
                      return SimPose();
                    }, CommandAccess::kRead);
}

}  // namespace robotd
