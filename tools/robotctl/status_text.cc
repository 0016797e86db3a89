#include "tools/robotctl/status_text.h"

#include <cctype>
#include <cstdio>
#include <sstream>

namespace robotctl {
namespace {

using nlohmann::json;

std::string Fixed(double value, int digits) {
  char text[64];
  std::snprintf(text, sizeof(text), "%.*f", digits, value);
  return text;
}

std::string Device(const json& device) {
  std::string text = device.value("driver", "?");
  if (text == "none") return text;
  text += device.value("connected", false) ? ": connected" : ": NOT CONNECTED";
  if (device.contains("width_px")) {
    text += ", " + std::to_string(device["width_px"].get<int>()) + "x" + std::to_string(device["height_px"].get<int>()) +
            " @ " + Fixed(device.value("rate_hz", 0.0), 1) + " Hz";
  }
  const std::string error = device.value("last_error", "");
  if (!error.empty()) text += " (last error: " + error + ")";
  if (device.value("errors", 0) > 0) text += ", " + std::to_string(device["errors"].get<int64_t>()) + " errors";
  if (device.value("reconnects", 0) > 0) text += ", " + std::to_string(device["reconnects"].get<int64_t>()) + " reconnects";
  return text;
}

// "streaming, 1234 frames" or "STALLED since 2026-12-20T21:03:04.123Z (3.2 s): no frame for 1.0 s".
std::string CameraFeed(const json& camera) {
  const json& health = camera["health"];
  const std::string state = health.value("state", "?");
  std::string text;
  if (state == "streaming" || state == "starting") {
    text = state;
  } else {
    for (char c : state) text += c == '_' ? ' ' : static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
    if (health["frames_missing_since"].is_string()) text += " since " + health["frames_missing_since"].get<std::string>();
    text += " (" + Fixed(health.value("seconds_since_frame", 0.0), 1) + " s without frames)";
    const std::string error = health.value("last_error", "");
    if (!error.empty()) text += ": " + error;
  }
  text += ", " + std::to_string(camera.value("frames", 0)) + " frames";
  if (health.value("wrong_size_frames", 0) > 0) text += ", " + std::to_string(health["wrong_size_frames"].get<int64_t>()) + " wrong-size dropped";
  if (health.value("faults", 0) > 0) text += ", " + std::to_string(health["faults"].get<int64_t>()) + " faults";
  return text;
}

std::string Goal(const json& goal) {
  const std::string kind = goal.value("kind", "goto");
  std::string text = "goal " + std::to_string(goal.value("goal_id", 0)) + " (" + kind + ")";
  if (goal.contains("node")) text += (kind == "goto" ? " to \"" : " \"") + goal.value("node", "") + "\"";
  text += ": " + goal.value("state", "?");
  if (goal.contains("phase")) text += " (" + goal["phase"].get<std::string>() + ")";
  if (goal.contains("shot")) {
    text += " shot " + std::to_string(goal.value("shot", 0)) + "/" + std::to_string(goal.value("shots", 0));
  }
  const std::string phase = goal.value("phase", "");
  if (phase == "localized" || phase == "localize") {
    if (goal.contains("confidence")) {
      text += goal["node"].is_string() ? " at \"" + goal["node"].get<std::string>() + "\"" : " nowhere";
      text += ", confidence " + Fixed(goal.value("confidence", 0.0), 2) + ", " +
              std::to_string(goal.value("inliers", 0)) + " inliers";
      if (goal.contains("yaw_deg")) text += ", yaw " + Fixed(goal.value("yaw_deg", 0.0), 1) + " deg";
    }
  } else if (phase == "homing" && goal.contains("next_node")) {
    text += " to \"" + goal.value("next_node", "") + "\"";
    if (goal.contains("action")) {
      const json& hv = goal["home_vector"];
      text += ", step " + std::to_string(goal.value("step", 0)) + ": " + goal.value("action", "") + " (" +
              goal.value("reason", "") + "), home vector " + Fixed(hv.value("magnitude", 0.0), 3) + " at " +
              Fixed(hv.value("direction_deg", 0.0), 0) + " deg, " + goal.value("alignment", "");
    }
  } else if (phase == "approach" && goal.contains("distance_m")) {
    text += " to \"" + goal.value("next_node", "") + "\": turn " + Fixed(goal.value("turn_deg", 0.0), 0) +
            " deg, drive " + Fixed(goal.value("distance_m", 0.0), 2) + " m";
  } else if (phase == "arrived") {
    text += " at \"" + goal.value("node", "") + "\" after " + std::to_string(goal.value("steps", 0)) + " steps";
  } else if (phase == "replan") {
    text += ": the robot is at \"" + goal.value("at", "") + "\", not \"" + goal.value("expected", "") + "\"";
  }
  if (goal.contains("error")) text += ": " + goal["error"].value("code", "") + ": " + goal["error"].value("message", "");
  return text;
}

}  // namespace

std::string StatusText(const json& s) {
  std::ostringstream out;
  out << "robotd " << s.value("version", "?") << ", up " << Fixed(s.value("uptime_s", 0.0), 1) << " s, pid "
      << s.value("pid", 0) << ", " << (s.value("healthy", false) ? "healthy" : "UNHEALTHY") << "\n";
  out << "config     " << s.value("config", "") << "\n";
  out << "socket     " << s.value("socket", "") << "\n";
  out << "data       " << s.value("data_dir", "") << "\n";
  if (s.contains("drivers")) {
    for (const char* name : {"camera", "ptu", "base", "heading"}) {
      if (s["drivers"].contains(name)) out << std::string(name) + std::string(11 - std::string(name).size(), ' ') << Device(s["drivers"][name]) << "\n";
    }
  }
  if (s.contains("threads")) {
    out << "threads   ";
    for (const auto& [name, thread] : s["threads"].items()) {
      out << " " << name << " " << (thread.value("running", false) ? "running" : "STOPPED") << " ("
          << Fixed(thread.value("seconds_since_progress", 0.0), 2) << " s)";
    }
    out << "\n";
  }
  if (s.contains("stats")) {
    const json& sch = s["stats"]["scheduler"];
    out << "frames     seen " << sch.value("frames_seen", 0) << ", processed " << sch.value("frames_processed", 0)
        << " (" << sch.value("frames_downscaled", 0) << " downscaled), skipped " << sch.value("frames_skipped", 0)
        << ", dropped " << sch.value("frames_dropped", 0) << ", deadline misses " << sch.value("deadline_misses", 0)
        << ", camera errors " << sch.value("camera_errors", 0) << "\n";
    out << "latency    p50 " << Fixed(sch["latency_ms"].value("p50", 0.0), 1) << " ms, p95 "
        << Fixed(sch["latency_ms"].value("p95", 0.0), 1) << " ms, p99 " << Fixed(sch["latency_ms"].value("p99", 0.0), 1)
        << " ms (budget " << Fixed(sch.value("budget_ms", 0.0), 1) << " ms), " << sch.value("workers", 0)
        << " workers " << Fixed(100 * sch.value("worker_utilisation", 0.0), 0) << "% busy\n";
    if (sch.contains("selector") && !sch["selector"].value("table", std::string()).empty()) {
      const json& sel = sch["selector"];
      out << "selector   ";
      if (sel.value("active", false)) {
        out << sel.value("describe", std::string()) << ": " << sel.value("decisions", 0) << " decisions, "
            << sel.value("discarded", 0) << " discarded";
        for (const auto& [method, count] : sel["chosen"].items()) out << ", " << method << " " << count.get<uint64_t>();
        out << "; " << Fixed(sel.value("mean_cpu_ms", 0.0), 2) << " ms CPU per frame\n";
      } else {
        out << "not used (fixed policy): " << sel.value("error", std::string()) << "\n";
      }
    }
    if (s["stats"].contains("camera") && s["stats"]["camera"].contains("health")) {
      out << "camera feed " << CameraFeed(s["stats"]["camera"]) << "\n";
    }
    const json& server = s["stats"]["server"];
    out << "clients    " << server.value("clients", 0) << " connected, " << server.value("requests", 0) << " requests\n";
  }
  if (s.contains("recognition")) {
    const json& rec = s["recognition"];
    out << "recognition " << rec.value("state", "?") << " (policy " << rec.value("policy", "?") << ", "
        << rec.value("sift_objects", 0) << " SIFT objects, " << rec.value("vt_classes", 0) << " VT classes)\n";
    for (const json& error : rec["errors"]) out << "  model error: " << error.get<std::string>() << "\n";
  }
  if (s.contains("navigator")) {
    const json& nav = s["navigator"];
    out << "navigator  " << nav.value("state", "?");
    if (nav.contains("goal")) out << ", " << Goal(nav["goal"]);
    if (nav.contains("last_goal")) out << "; last " << Goal(nav["last_goal"]);
    out << "\n";
  }
  if (s.contains("dashboard") && s["dashboard"].is_object()) {
    const json& dash = s["dashboard"];
    out << "dashboard  ";
    if (dash.contains("error")) {
      out << "off: " << dash.value("error", std::string()) << "\n";
    } else {
      out << dash.value("url", std::string()) << " (" << dash.value("event_streams", 0) << " pages open"
          << (dash.value("moving_commands", false) ? "" : "; read-only, no token") << ")\n";
    }
  }
  return out.str();
}

std::string EventText(const json& event) {
  const std::string stream = event.value("event", "?");
  const json& data = event.contains("data") ? event["data"] : json::object();
  if (stream == "nav") return "[nav] " + Goal(data);
  if (stream == "stats" && data.contains("scheduler")) {
    const json& sch = data["scheduler"];
    return "[stats] frames " + std::to_string(sch.value("frames_seen", 0)) + " seen, " +
           std::to_string(sch.value("frames_dropped", 0)) + " dropped, " + std::to_string(sch.value("deadline_misses", 0)) +
           " late, latency p50 " + Fixed(sch["latency_ms"].value("p50", 0.0), 1) + " ms p99 " +
           Fixed(sch["latency_ms"].value("p99", 0.0), 1) + " ms, clients " +
           std::to_string(data["server"].value("clients", 0)) +
           (data.contains("camera") && data["camera"].contains("health") ? ", camera " + CameraFeed(data["camera"]) : "");
  }
  if (stream == "detections" && data.contains("detections")) {
    std::string text = "[detections] frame " + std::to_string(data.value("frame_sequence", 0)) + " (" +
                       data.value("method", "?") + ")";
    if (data["ptu"].is_object()) {
      text += " pan " + Fixed(data["ptu"].value("pan_deg", 0.0), 1) + " tilt " + Fixed(data["ptu"].value("tilt_deg", 0.0), 1);
    }
    for (const json& d : data["detections"]) {
      const json& box = d["box"];
      text += "\n  " + d.value("object", "?") + " " + d.value("method", "?") + " score " + Fixed(d.value("score", 0.0), 2) +
              ", " + std::to_string(d.value("inliers", 0)) + " inliers, box " + Fixed(box.value("x_px", 0.0), 0) + "," +
              Fixed(box.value("y_px", 0.0), 0) + " " + Fixed(box.value("width_px", 0.0), 0) + "x" +
              Fixed(box.value("height_px", 0.0), 0);
    }
    return text;
  }
  return "[" + stream + "] " + data.dump();
}

// The first line of a device's status: driver, connection, last error, owner.
void DeviceLine(std::ostringstream& out, const char* device, const json& s) {
  out << device << " " << s.value("driver", "?")
      << (s.value("connected", false) ? ": connected" : ": NOT CONNECTED");
  if (!s.value("last_error", std::string()).empty()) out << " (last error: " << s["last_error"].get<std::string>() << ")";
  if (!s.value("owner", std::string()).empty()) out << ", owned by " << s["owner"].get<std::string>();
  out << "\n";
}

std::string PtuText(const json& s) {
  std::ostringstream out;
  DeviceLine(out, "ptu", s);
  if (s.contains("pan_deg")) {
    const json& l = s["limits"];
    for (const std::string axis : {"pan", "tilt"}) {
      auto limit = [&](const std::string& key, int digits) { return Fixed(l[key].get<double>(), digits); };
      out << (axis == "pan" ? "pan  " : "tilt ") << Fixed(s[axis + "_deg"].get<double>(), 2) << " deg in ["
          << limit(axis + "_min_deg", 1) << ", " << limit(axis + "_max_deg", 1) << "], step "
          << limit(axis + "_resolution_deg", 4) << " deg, max " << limit("max_" + axis + "_speed_dps", 1)
          << " deg/s\n";
    }
  }
  return out.str();
}

std::string BaseText(const json& s) {
  std::ostringstream out;
  DeviceLine(out, "base", s);
  if (s.contains("odometry")) {
    const json& o = s["odometry"];
    out << "odometry x " << Fixed(o["x_m"].get<double>(), 3) << " m, y " << Fixed(o["y_m"].get<double>(), 3) << " m, theta "
        << Fixed(o["theta_deg"].get<double>(), 1) << " deg\n";
    out << "speed    " << Fixed(s["linear_mps"].get<double>(), 3) << " m/s, " << Fixed(s["angular_dps"].get<double>(), 1)
        << " deg/s" << (s.value("stalled", false) ? ", STALLED" : "")
        << (s.value("motors_enabled", false) ? ", motors enabled" : ", motors disabled") << "\n";
    out << "battery  " << Fixed(s["battery_v"].get<double>(), 1) << " V\n";
  }
  return out.str();
}

}  // namespace robotctl
