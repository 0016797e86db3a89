#include "tools/robotctl/navigation_cli.h"

#include <cstdio>
#include <filesystem>

namespace robotctl {

using nlohmann::json;

namespace {

std::string Fixed(double value, int decimals) {
  char text[64];
  std::snprintf(text, sizeof text, "%.*f", decimals, value);
  return text;
}

std::string PoseText(const json& pose) {
  return "x " + Fixed(pose.value("x_m", 0.0), 2) + " m, y " + Fixed(pose.value("y_m", 0.0), 2) + " m, theta " +
         Fixed(pose.value("theta_deg", 0.0), 1) + " deg";
}

std::string MapListText(const json& result) {
  std::string text = "map " + result.value("map", "") + ": " + std::to_string(result["nodes"].size()) + " nodes, " +
                     std::to_string(result["edges"].size()) + " edges\n";
  for (const json& node : result["nodes"]) {
    text += "  " + node.value("name", "") + "  (" + std::to_string(node.value("features", 0)) + " features, at " +
            PoseText(node["pose_hint"]) + ")\n";
  }
  for (const json& edge : result["edges"]) {
    text += "  " + edge.value("from", "") + " -- " + edge.value("to", "") + "  " +
            Fixed(edge.value("length_m", 0.0), 2) + " m" + (edge.value("traversable", true) ? "" : " (blocked)") + "\n";
  }
  if (result.contains("damage")) {
    for (const json& d : result["damage"]) {
      text += "  damaged: " + d.value("node", std::string("?")) + ": " + d.value("reason", "") + "\n";
    }
  }
  if (result.contains("load_error")) text += "  cannot load: " + result.value("load_error", "") + "\n";
  return text;
}

std::string MapShowText(const json& r) {
  std::string text = r.value("name", "") + ": " + std::to_string(r.value("features", 0)) + " features (" +
                     r.value("detectors", "") + "), heading " + Fixed(r.value("heading_deg", 0.0), 1) +
                     " deg, pose hint " + PoseText(r["pose_hint"]) + "\n";
  if (r.contains("true_pose")) text += "  true pose " + PoseText(r["true_pose"]) + "\n";
  for (const json& n : r["neighbours"]) {
    text += "  -> " + n.value("node", "") + "  " + Fixed(n.value("length_m", 0.0), 2) + " m\n";
  }
  return text;
}

}  // namespace

static std::string PanoramaResultText(const json& result) {
  std::string text = "panorama " + result.value("path", "") + " (" + std::to_string(result.value("width_px", 0)) +
                     "x" + std::to_string(result.value("height_px", 0)) + "), " +
                     std::to_string(result["shots"].size()) + " shots, " +
                     std::to_string(result.value("features", 0)) + " place features (" +
                     result.value("detectors", "") + ")";
  if (!result.value("closes_circle", true)) {
    text += ", uncovered sector " + Fixed(result.value("uncovered_deg", 0.0), 1) + " deg";
  }
  const json& methods = result["methods"];
  text += "\n  registration: " + std::to_string(methods.value("features", 0)) + " by features, " +
          std::to_string(methods.value("edges", 0)) + " by edges, " + std::to_string(methods.value("ptu", 0)) +
          " by the PTU angle";
  const json& timings = result["timings"];
  text += "\n  acquisition " + Fixed(timings.value("acquisition_s", 0.0), 2) + " s, compute after the last shot " +
          Fixed(timings.value("after_last_shot_cpu_ms", 0.0), 0) + " ms CPU";
  if (result.contains("node")) text += "\n  stored as node \"" + result.value("node", "") + "\" in " + result.value("map", "");
  return text;
}

static std::string LocalizeResultText(const json& r) {
  std::string text = r["node"].is_string() ? "at \"" + r["node"].get<std::string>() + "\"" : std::string("not localized");
  text += " (confidence " + Fixed(r.value("confidence", 0.0), 2) + ", " + std::to_string(r.value("inliers", 0)) +
          " inliers";
  if (r["runner_up"].is_string()) {
    text += "; runner-up \"" + r["runner_up"].get<std::string>() + "\" " +
            std::to_string(r.value("runner_up_inliers", 0));
  }
  text += ")";
  if (r.contains("yaw_deg")) text += ", yaw " + Fixed(r.value("yaw_deg", 0.0), 1) + " deg";
  const json& t = r["timings"];
  text += "\n  " + r.value("mode", "") + ": capture " + Fixed(r["capture"].value("capture_s", 0.0), 2) +
          " s, re-ranking " + Fixed(t.value("reranking_s", 0.0) * 1000, 1) + " ms, matching " +
          Fixed(t.value("matching_s", 0.0) * 1000, 1) + " ms, verification " +
          Fixed(t.value("verification_s", 0.0) * 1000, 1) + " ms (" + std::to_string(r.value("verified", 0)) +
          " nodes verified" + (r.value("reranked", false) ? ", re-ranked" : ", exhaustive") + ")";
  if (r.contains("true_pose")) text += "\n  true pose " + PoseText(r["true_pose"]);
  if (r.contains("node_true_pose")) text += "; the node's " + PoseText(r["node_true_pose"]);
  if (r.contains("warnings")) {
    for (const json& w : r["warnings"]) text += "\n  warning: " + w.get<std::string>();
  }
  return text;
}

std::string GotoResultText(const json& r) {
  std::string text = "arrived at \"" + r.value("node", "") + "\" after " + std::to_string(r.value("homing_steps", 0)) +
                     " homing steps, " + Fixed(r.value("path_length_m", 0.0), 2) + " m driven, " +
                     Fixed(r.value("time_s", 0.0), 1) + " s (" + r.value("alignment", "") + " alignment)";
  if (r.contains("path")) {
    text += "\n  path";
    for (const json& n : r["path"]) text += " " + n.get<std::string>();
  }
  if (r.contains("true_error_m")) {
    text += "\n  true pose " + PoseText(r["true_pose"]) + ", " + Fixed(r.value("true_error_m", 0.0), 2) +
            " m from the node";
  }
  if (r.contains("picture")) text += "\n  picture " + r.value("picture", "");
  return text;
}

void NavigationCli::Add(CLI::App& app) {
  localize_ = app.add_subcommand("localize", "which map node the robot is at (a panorama, or --single view)");
  localize_->add_flag("--single", single_, "one camera view instead of a panorama (thesis 3.4.2)");
  localize_->add_flag("--no-wait", no_wait_, "print the goal id and return at once");
  localize_->add_option("--wait-timeout", wait_s_, "seconds to wait for the result")->capture_default_str();
  panorama_ = app.add_subcommand("panorama", "sweep the pan-tilt unit and write a stitched panorama here");
  panorama_->add_flag("--no-wait", no_wait_, "print the goal id and return at once");
  panorama_->add_option("--wait-timeout", wait_s_, "seconds to wait for the result")->capture_default_str();

  auto* map = app.add_subcommand("map", "the topological map");
  map->require_subcommand(1);
  add_node_ = map->add_subcommand("add-node", "take a panorama here and store it as a node");
  add_node_->add_option("name", name_, "node name")->required();
  add_node_->add_flag("--replace", replace_, "replace a node of that name (keeps its links)");
  add_node_->add_flag("--no-wait", no_wait_, "print the goal id and return at once");
  add_node_->add_option("--wait-timeout", wait_s_, "seconds to wait for the result")->capture_default_str();
  link_ = map->add_subcommand("link", "link two nodes");
  link_->add_option("from", from_, "node")->required();
  link_->add_option("to", to_, "node")->required();
  link_->add_option("--length", length_m_, "measured length, metres (default: from the pose hints)");
  unlink_ = map->add_subcommand("unlink", "remove a link");
  unlink_->add_option("from", from_, "node")->required();
  unlink_->add_option("to", to_, "node")->required();
  remove_ = map->add_subcommand("remove", "remove a node and its links");
  remove_->add_option("name", name_, "node")->required();
  list_ = map->add_subcommand("list", "nodes and links");
  show_ = map->add_subcommand("show", "one node");
  show_->add_option("name", name_, "node")->required();
  render_ = map->add_subcommand("render", "draw the map as a PNG");
  render_->add_option("--path", render_path_, "PNG to write, in the daemon's data_dir or daemon.file_dirs (default: <data_dir>/map.png)");

  auto* sim = app.add_subcommand("sim", "the simulated world (only with the simulated drivers)");
  sim->require_subcommand(1);
  sim_place_ = sim->add_subcommand("place", "put the robot at a named spot or a pose");
  sim_place_->add_option("spot", spot_, "a spot of the world file");
  sim_place_->add_option("--x", x_m_, "x, metres");
  sim_place_->add_option("--y", y_m_, "y, metres");
  sim_place_->add_option("--theta", theta_deg_, "heading, degrees counter-clockwise from +x");
  sim_pose_ = sim->add_subcommand("pose", "the robot's true pose");
  sim_camera_fault_ = sim->add_subcommand("camera-fault", "make the mock camera fail like hardware, or heal it");
  sim_camera_fault_->add_option("mode", camera_fault_, "stall, wrong_size, vanish or none")->required();
}

int NavigationCli::RunGoal(robotd::Client& client, const Options& options, const std::string& cmd, const json& args,
                           const ResultText& text) {
  // The goal's events reach the client that sent it without a subscription.
  const json reply = client.Call(cmd, args, Timeout(options.timeout_s));
  const int rc = Report(reply, options, [&](const json& result) {
    return no_wait_ ? "goal " + std::to_string(result.value("goal_id", 0)) + " (" + cmd + ") accepted" : std::string();
  });
  if (rc != 0 || no_wait_) return rc;
  return WaitForGoal(client, reply["result"]["goal_id"].get<uint64_t>(), options, wait_s_,
                     text ? text : ResultText(PanoramaResultText));
}

std::optional<int> NavigationCli::Run(robotd::Client& client, const Options& options) {
  const auto timeout = Timeout(options.timeout_s);
  if (*panorama_) return RunGoal(client, options, "panorama", json::object());
  if (*localize_) return RunGoal(client, options, "localize", {{"single", single_}}, LocalizeResultText);
  if (*add_node_) return RunGoal(client, options, "map.add_node", {{"name", name_}, {"replace", replace_}});
  if (*link_) {
    json args{{"from", from_}, {"to", to_}};
    if (length_m_) args["length_m"] = *length_m_;
    return Report(client.Call("map.link", args, timeout), options, [](const json& r) {
      return "linked " + r.value("from", "") + " -- " + r.value("to", "") + " (" + Fixed(r.value("length_m", 0.0), 2) +
             " m)";
    });
  }
  if (*unlink_) {
    return Report(client.Call("map.unlink", {{"from", from_}, {"to", to_}}, timeout), options,
                  [](const json& r) { return "unlinked " + r.value("from", "") + " -- " + r.value("to", ""); });
  }
  if (*remove_) {
    return Report(client.Call("map.remove", {{"name", name_}}, timeout), options,
                  [](const json& r) { return "removed " + r.value("name", ""); });
  }
  if (*list_) return Report(client.Call("map.list", json::object(), timeout), options, MapListText);
  if (*show_) return Report(client.Call("map.show", {{"name", name_}}, timeout), options, MapShowText);
  if (*render_) {
    json args = json::object();
    if (!render_path_.empty()) args["path"] = std::filesystem::absolute(render_path_).string();
    return Report(client.Call("map.render", args, timeout), options,
                  [](const json& r) { return "wrote " + r.value("path", ""); });
  }
  if (*sim_place_) {
    json args = json::object();
    if (!spot_.empty()) args["spot"] = spot_;
    if (x_m_) args["x_m"] = *x_m_;
    if (y_m_) args["y_m"] = *y_m_;
    if (theta_deg_) args["theta_deg"] = *theta_deg_;
    return Report(client.Call("sim.place", args, timeout), options,
                  [](const json& r) { return "robot at " + PoseText(r); });
  }
  if (*sim_pose_) {
    return Report(client.Call("sim.pose", json::object(), timeout), options, [](const json& r) { return PoseText(r); });
  }
  if (*sim_camera_fault_) {
    return Report(client.Call("sim.camera_fault", {{"mode", camera_fault_}}, timeout), options, [](const json& r) {
      return "camera fault " + r.value("mode", "") + " (was " + r.value("previous", "") + ")";
    });
  }
  return std::nullopt;
}

}  // namespace robotctl
