#include "daemon/dashboard_server.h"

#include <arpa/inet.h>
#include <httplib.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <thread>

#include "core/atomic_file.h"
#include "core/logging.h"
#include "core/options_check.h"
#include "core/units.h"
#include "daemon/dashboard_assets.h"
#include "daemon/dashboard_token.h"
#include "daemon/process_usage.h"

namespace robotd {
namespace dashboard_server_cc {

using protocol::Json;

// "localhost", "::1" or an IPv4 literal in 127.0.0.0/8; a name such as "127.example.com" is not.
bool IsLoopbackHost(const std::string& host) {
  if (host == "localhost" || host == "::1") return true;
  in_addr address{};
  return inet_pton(AF_INET, host.c_str(), &address) == 1 && (ntohl(address.s_addr) >> 24) == 127;
}

// The Host header of a request to a loopback dashboard must name loopback too: a page of another
// site that rebinds its DNS name to 127.0.0.1 would otherwise read the robot's views.
bool HostHeaderAllowed(const std::string& header) {
  std::string host = header;
  if (!host.empty() && host.front() == '[') {
    host = host.substr(1, host.find(']') == std::string::npos ? std::string::npos : host.find(']') - 1);
  } else if (const size_t colon = host.rfind(':'); colon != std::string::npos) {
    host = host.substr(0, colon);
  }
  return IsLoopbackHost(host);
}

int HttpStatusOf(const std::string& code) {
  if (code == protocol::kInvalidArgs || code == protocol::kInvalidRequest) return 400;
  if (code == protocol::kNotAllowed) return 403;
  if (code == protocol::kNotFound || code == protocol::kUnknownCommand) return 404;
  if (code == protocol::kBusy) return 409;
  if (code == protocol::kDeviceError) return 502;
  return 500;
}

void SendJson(httplib::Response& response, const Json& body, int status = 200) {
  response.status = status;
  response.set_header("Cache-Control", "no-store");
  response.set_content(body.dump(), "application/json");
}

void SendError(httplib::Response& response, int status, const std::string& code, const std::string& message) {
  SendJson(response, {{"ok", false}, {"error", {{"code", code}, {"message", message}}}}, status);
}

// A command's reply line as the HTTP answer: 200 with {ok, result}, or the error's status.
void SendReply(httplib::Response& response, const Json& reply) {
  if (reply.value("ok", false)) {
    SendJson(response, reply);
  } else {
    SendJson(response, reply, HttpStatusOf(reply["error"].value("code", protocol::kInternal)));
  }
}

std::string_view ImageTypeOf(const std::string& bytes) {
  if (bytes.rfind("\x89PNG", 0) == 0) return "image/png";
  if (bytes.rfind("\xFF\xD8", 0) == 0) return "image/jpeg";
  return "application/octet-stream";
}

// Streams whose events replace older ones a slow page has not read yet.
bool Coalesces(const std::string& stream) { return stream == protocol::kStatsStream; }

// The streams a page gets: the public ones of the protocol (a client's own `recognize` answers stay
// with that client).
bool IsPublicStream(const std::string& stream) {
  for (const std::string& name : protocol::StreamNames()) {
    if (name == stream) return true;
  }
  return false;
}

// A counted slot of a bounded resource; empty when none was free.
class Slot {
 public:
  Slot(std::atomic<int>& used, int limit) : used_(&used) {
    if (used_->fetch_add(1) >= limit) {
      used_->fetch_sub(1);
      used_ = nullptr;
    }
  }
  ~Slot() {
    if (used_) used_->fetch_sub(1);
  }
  Slot(const Slot&) = delete;
  Slot& operator=(const Slot&) = delete;
  explicit operator bool() const { return used_ != nullptr; }

 private:
  std::atomic<int>* used_;
};

}  // namespace dashboard_server_cc

using protocol::Json;
using namespace dashboard_server_cc;

void DashboardOptions::Check() const {
  OptionsCheck check("DashboardOptions");
  if (!enabled) return;
  check.NotEmpty("host", host)
      .InRange("port", port, 0, 65535)
      .InRange("threads", threads, 2, 64)
      .InRange("max_streams", max_streams, 1, 64)
      .That(threads >= 2 * max_streams + 2, "threads",
            "must be at least 2 * max_streams + 2 (event streams and frame polls each hold a thread), got " +
                std::to_string(threads))
      .That(allow_remote || IsLoopbackHost(host), "host",
            "\"" + host + "\" is not a loopback address; set allow_remote = true to serve other hosts")
      .That(token_file.empty() || token_file.is_absolute(), "token_file",
            "must be absolute, got " + token_file.string())
      .InRange("frame_poll_s", frame_poll_s, 0.1, 30);
  events.Check();
  frames.Check();
}

DashboardServer::DashboardServer(DashboardOptions options, Server& commands, const MapStore& map,
                                 std::shared_ptr<FrameMailbox> frames, Json world_plan)
    : options_(std::move(options)),
      commands_(commands),
      map_(map),
      world_plan_(std::move(world_plan)),
      http_(std::make_unique<httplib::Server>()),
      fanout_([this] {
        options_.Check();
        EventFanoutOptions events = options_.events;
        events.max_subscribers = static_cast<size_t>(options_.max_streams);
        return events;
      }()),
      frames_(options_.frames, std::move(frames)) {
  const size_t threads = static_cast<size_t>(options_.threads);
  http_->new_task_queue = [threads] { return new httplib::ThreadPool(threads); };
  // A page that stops reading is dropped after this long, its worker freed.
  http_->set_read_timeout(5, 0);
  http_->set_write_timeout(2, 0);
  http_->set_keep_alive_timeout(2);
  http_->set_payload_max_length(64 * 1024);
  Routes();
}

DashboardServer::~DashboardServer() { Stop(); }

void DashboardServer::Bind() {
  auto log = Logger("dashboard");
  if (options_.token.empty() && !options_.token_file.empty()) {
    options_.token = LoadOrCreateToken(options_.token_file);
  }
  if (options_.token.empty())
    log->warn("no token configured: the dashboard is read-only (goto and cancel refused)");
  if (options_.port == 0) {
    bound_port_ = http_->bind_to_any_port(options_.host);
    bound_ = bound_port_ > 0;
  } else {
    bound_ = http_->bind_to_port(options_.host, options_.port);
    bound_port_ = options_.port;
  }
  if (!bound_) {
    // httplib reports no cause; errno is the failed socket()/bind()'s.
    throw ServerError("dashboard: cannot listen on " + options_.host + ":" + std::to_string(options_.port) +
                      ": " + std::strerror(errno));
  }
  log->info("dashboard on {}{}", url(),
            options_.token_file.empty() ? "" : " (token in " + options_.token_file.string() + ")");
}

std::string DashboardServer::url() const {
  const bool v6 = options_.host.find(':') != std::string::npos;
  return "http://" + (v6 ? "[" + options_.host + "]" : options_.host) + ":" + std::to_string(bound_port_) +
         "/";
}

void DashboardServer::Start() {
  if (!bound_) throw std::logic_error("DashboardServer::Start before Bind");
  frames_.Start();
  listener_.Start([this] {
    in_listen_.store(true);
    if (!listener_.stop_requested()) {
      http_->listen_after_bind();
      if (!listener_.stop_requested())
        Logger("dashboard")->error("the HTTP listener ended; the dashboard is down");
    }
    in_listen_.store(false);
    listener_.WaitFor(std::chrono::seconds(1));
  });
}

void DashboardServer::Stop() {
  fanout_.Close();
  frames_.Stop();
  listener_.RequestStop();
  // httplib's stop() only acts once its listener runs: wait for the step to be past listen().
  bool stopped = false;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(3);
  while (in_listen_.load() && std::chrono::steady_clock::now() < deadline) {
    if (!stopped && http_->is_running()) {
      http_->stop();
      stopped = true;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  listener_.Stop();
}

void DashboardServer::OnEvent(const Event& event) {
  if (fanout_.subscribers() == 0 || !IsPublicStream(event.stream)) return;
  fanout_.Publish(event.stream, event.data.dump(-1, ' ', false, Json::error_handler_t::replace),
                  Coalesces(event.stream));
}

Json DashboardServer::Run(const std::string& cmd, Json args) {
  protocol::Request request{Json(next_request_id_.fetch_add(1)), cmd, std::move(args)};
  std::future<std::string> reply = commands_.Execute(CommandContext{kDashboardClientId}, std::move(request));
  if (reply.wait_for(std::chrono::seconds(5)) != std::future_status::ready) {
    return {{"ok", false},
            {"error", {{"code", protocol::kInternal}, {"message", cmd + ": no reply within 5 s"}}}};
  }
  return Json::parse(reply.get());
}

Json DashboardServer::UsageJson() {
  const std::optional<ProcessUsage> usage = ReadProcessUsage();
  if (!usage) return nullptr;
  const double now_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
  Json json{{"cpu_s", usage->cpu_s}, {"resident_mb", usage->resident_mb}, {"cpu_percent", nullptr}};
  std::lock_guard lock(usage_mutex_);
  // CPU percentage of one core over the interval since the previous snapshot (of any page).
  if (last_usage_ && now_s - last_usage_->first > 0.2) {
    json["cpu_percent"] = 100.0 * (usage->cpu_s - last_usage_->second) / (now_s - last_usage_->first);
  }
  if (!last_usage_ || now_s - last_usage_->first > 0.2) last_usage_ = {now_s, usage->cpu_s};
  return json;
}

Json DashboardServer::Status() const {
  return {{"url", url()},
          {"running", listener_.running()},
          {"event_streams", fanout_.subscribers()},
          {"events_dropped", fanout_.dropped()},
          {"frames_encoded", frames_.encoded()},
          {"watched", frames_.watched()},
          {"refused", refused_.load()},
          {"moving_commands", !options_.token.empty()}};
}

void DashboardServer::Routes() {
  httplib::Server& http = *http_;
  http.set_pre_routing_handler([this](const httplib::Request& request, httplib::Response& response) {
    if (!options_.allow_remote && !HostHeaderAllowed(request.get_header_value("Host"))) {
      SendError(response, 403, protocol::kNotAllowed,
                "this dashboard answers only requests addressed to loopback");
      return httplib::Server::HandlerResponse::Handled;
    }
    return httplib::Server::HandlerResponse::Unhandled;
  });

  size_t count = 0;
  const DashboardAsset* assets = DashboardAssets(count);
  for (size_t i = 0; i < count; ++i) {
    const DashboardAsset asset = assets[i];
    auto serve = [asset](const httplib::Request&, httplib::Response& response) {
      response.set_content(asset.bytes.data(), asset.bytes.size(), std::string(asset.content_type).c_str());
    };
    http.Get(std::string(asset.path), serve);
    if (asset.path == "/index.html") http.Get("/", serve);
  }

  // Snapshots: each is the reply of the daemon's own command, as robotctl would get it.
  http.Get("/api/status", [this](const httplib::Request&, httplib::Response& response) {
    Json reply = Run("status", Json::object());
    if (reply.value("ok", false)) {
      reply["result"]["process"] = UsageJson();
      reply["result"]["dashboard"] = Status();
    }
    SendReply(response, reply);
  });
  http.Get("/api/map", [this](const httplib::Request&, httplib::Response& response) {
    SendReply(response, Run("map.list", Json::object()));
  });
  http.Get("/api/pose", [this](const httplib::Request&, httplib::Response& response) {
    const Json base = Run("base.status", Json::object());
    const Json truth = Run("sim.pose", Json::object());
    Json result{{"odometry", nullptr}, {"true_pose", nullptr}};
    if (base.value("ok", false) && base["result"].contains("odometry"))
      result["odometry"] = base["result"]["odometry"];
    if (truth.value("ok", false)) result["true_pose"] = truth["result"];
    SendJson(response, {{"ok", true}, {"result", result}});
  });
  http.Get("/api/world", [this](const httplib::Request&, httplib::Response& response) {
    SendJson(response, {{"ok", true}, {"result", world_plan_}});
  });
  http.Get("/api/thumbnail", [this](const httplib::Request& request, httplib::Response& response) {
    const std::string name = request.get_param_value("node");
    std::optional<std::string> bytes =
        map_.Read([&](const navigation::TopologicalMap& map) -> std::optional<std::string> {
          const navigation::MapNode* node = map.Find(name);
          if (node == nullptr || node->thumbnail.empty()) return std::nullopt;
          return node->thumbnail;
        });
    if (!bytes) return SendError(response, 404, protocol::kNotFound, "no thumbnail of node \"" + name + "\"");
    response.set_header("Cache-Control", "max-age=10");
    response.set_content(*bytes, std::string(ImageTypeOf(*bytes)).c_str());
  });

  // The camera: a long poll for the next encoded frame (204 when none came within frame_poll_s).
  http.Get("/api/frame", [this](const httplib::Request& request, httplib::Response& response) {
    Slot slot(frame_polls_, options_.max_streams);
    if (!slot) return SendError(response, 503, protocol::kBusy, "too many frame polls at once");
    uint64_t have = 0;
    try {
      if (request.has_param("have")) have = std::stoull(request.get_param_value("have"));
    } catch (const std::exception&) {
      return SendError(response, 400, protocol::kInvalidArgs, "have: not a frame sequence number");
    }
    std::shared_ptr<const EncodedFrame> frame =
        frames_.Next(have, std::chrono::duration<double>(options_.frame_poll_s));
    if (!frame) {
      response.status = 204;
      return;
    }
    response.set_header("Cache-Control", "no-store");
    response.set_header("X-Frame-Sequence", std::to_string(frame->sequence));
    response.set_header("X-Frame-Exposure-S", std::to_string(frame->exposure_s));
    response.set_header("X-Frame-Width", std::to_string(frame->width_px));
    response.set_header("X-Frame-Height", std::to_string(frame->height_px));
    response.set_header("Access-Control-Expose-Headers", "X-Frame-Sequence");
    // The bytes are copied once here; the encoder's frame may be replaced meanwhile.
    response.set_content(frame->jpeg, "image/jpeg");
  });

  // The event streams of the protocol (stats, nav, detections) as Server-Sent Events.
  http.Get("/api/events", [this](const httplib::Request&, httplib::Response& response) {
    std::shared_ptr<EventFanout::Subscription> subscription = fanout_.Subscribe();
    if (!subscription) return SendError(response, 503, protocol::kBusy, "too many event streams at once");
    response.set_header("Cache-Control", "no-store");
    response.set_header("X-Accel-Buffering", "no");
    auto quiet_since =
        std::make_shared<std::chrono::steady_clock::time_point>(std::chrono::steady_clock::now());
    auto greeted = std::make_shared<bool>(false);
    response.set_chunked_content_provider(
        "text/event-stream",
        [subscription, quiet_since, greeted](size_t, httplib::DataSink& sink) {
          auto send = [&sink](const std::string& text) { return sink.write(text.data(), text.size()); };
          if (!*greeted) {
            *greeted = true;
            return send("retry: 2000\nevent: hello\ndata: {}\n\n");
          }
          std::optional<FanoutMessage> message = subscription->Next(std::chrono::milliseconds(500));
          if (!message) {
            if (subscription->closed()) {
              sink.done();
              return true;
            }
            // A comment now and then: a page that went away is noticed when the write fails.
            if (std::chrono::steady_clock::now() - *quiet_since < std::chrono::seconds(5)) return true;
            *quiet_since = std::chrono::steady_clock::now();
            return send(": idle\n\n");
          }
          *quiet_since = std::chrono::steady_clock::now();
          std::string text;
          if (message->dropped_before > 0) {
            text += "event: dropped\ndata: {\"missed\":" + std::to_string(message->dropped_before) + "}\n\n";
          }
          text += "event: " + message->stream + "\ndata: " + message->data + "\n\n";
          return send(text);
        },
        [subscription](bool) {});
  });

  // What moves the robot needs the token (Authorization: Bearer <token>).
  auto authorized = [this](const httplib::Request& request, httplib::Response& response) {
    if (options_.token.empty()) {
      refused_.fetch_add(1);
      SendError(
          response, 403, protocol::kNotAllowed,
          "no dashboard token is configured ([dashboard] token or token_file): moving commands are off");
      return false;
    }
    const std::string header = request.get_header_value("Authorization");
    const std::string_view prefix = "Bearer ";
    const std::string given = header.rfind(prefix, 0) == 0 ? header.substr(prefix.size()) : "";
    if (!TokenMatches(options_.token, given)) {
      refused_.fetch_add(1);
      Logger("dashboard")
          ->warn("refused {} from {}: {}", request.path, request.remote_addr,
                 given.empty() ? "no token" : "wrong token");
      SendError(response, 401, protocol::kNotAllowed, "a valid token is needed to move the robot");
      return false;
    }
    return true;
  };
  auto body_json = [](const httplib::Request& request, httplib::Response& response) -> std::optional<Json> {
    Json body = Json::parse(request.body, nullptr, false);
    if (body.is_discarded() || !body.is_object()) {
      SendError(response, 400, protocol::kInvalidRequest, "the body must be a JSON object");
      return std::nullopt;
    }
    return body;
  };
  http.Post("/api/goto",
            [this, authorized, body_json](const httplib::Request& request, httplib::Response& response) {
              if (!authorized(request, response)) return;
              if (auto body = body_json(request, response))
                SendReply(response, Run("goto", std::move(*body)));
            });
  http.Post("/api/cancel",
            [this, authorized, body_json](const httplib::Request& request, httplib::Response& response) {
              if (!authorized(request, response)) return;
              if (auto body = body_json(request, response))
                SendReply(response, Run("cancel", std::move(*body)));
            });
}

Json WorldPlanJson(const drivers::sim::World& world) {
  Json panels = Json::array();
  for (const drivers::sim::Panel& panel : world.panels) {
    if (panel.bottom_m > 1.5) continue;  // above a person's head: not part of the floor plan
    panels.push_back({{"from", {panel.from.x, panel.from.y}},
                      {"to", {panel.to.x, panel.to.y}},
                      {"obstacle", panel.obstacle},
                      {"owner", panel.owner}});
  }
  Json spots = Json::array();
  for (const drivers::sim::Spot& spot : world.spots) {
    spots.push_back({{"name", spot.name},
                     {"x_m", spot.pose.x_m},
                     {"y_m", spot.pose.y_m},
                     {"theta_deg", spot.pose.theta_rad / kDegree}});
  }
  return {{"name", world.name}, {"panels", panels}, {"spots", spots}};
}

}  // namespace robotd
