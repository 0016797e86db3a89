#pragma once
// The browser dashboard (docs/dashboard.md): a small HTTP server on loopback, off unless
// configured, serving the page (static files built into the binary), JSON snapshots (status,
// map, poses, the simulated world's plan), the camera image as JPEG long polls, the daemon's
// event streams as Server-Sent Events, and `goto` / `cancel` behind a token. Every command goes
// through the command server's own handlers (Server::Execute, on the server thread), so the page
// and robotctl behave the same; events are the ones socket clients get (Server's event observer).
//
// Threads: httplib's listener on a LoopThread and a fixed pool of `threads` workers; event
// streams and frame polls hold a worker each while they wait, so at most `max_streams` of each
// are served at a time and the other workers stay free for snapshots and commands. Nothing of
// this runs on the robot's own loops: the server thread only copies each event into the
// subscribers' bounded queues (none when no page is open), and frames are encoded on their own
// thread only while a page asks for them.
#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "core/loop_thread.h"
#include "daemon/dashboard_frames.h"
#include "daemon/event_fanout.h"
#include "daemon/event_hub.h"
#include "daemon/map_store.h"
#include "daemon/server.h"
#include "drivers/sim/world.h"

namespace httplib {
class Server;
}

namespace robotd {

struct DashboardOptions {
  bool enabled = false;            // [dashboard] listen given
  std::string host = "127.0.0.1";  // numeric address or "localhost"
  int port = 8080;                 // 0: any free port (tests; port() tells which)
  bool allow_remote = false;       // a host other than loopback needs this (and the README's warning)
  // The token of `goto` and `cancel`; empty: taken from token_file; both empty: moving commands
  // are refused (read-only views work).
  std::string token;
  std::filesystem::path token_file;  // absolute; created with a random token when missing
  int threads = 8;                   // httplib worker pool
  int max_streams = 3;               // concurrent event streams, and concurrent frame polls
  EventFanoutOptions events;         // max_subscribers is max_streams
  DashboardFramesOptions frames;
  double frame_poll_s = 2;  // longest wait of a frame poll before "204 no new frame"
  void Check() const;
};

// The client id under which the dashboard's commands run (no socket client ever gets it), so a
// goal started from the page addresses its feedback to nobody in particular: the page follows
// every goal on the "nav" stream, as `robotctl watch` would.
inline constexpr uint64_t kDashboardClientId = UINT64_MAX;

class DashboardServer {
 public:
  // `world_plan`: the simulated world's floor plan as JSON (null when not simulated).
  DashboardServer(DashboardOptions options, Server& commands, const MapStore& map,
                  std::shared_ptr<FrameMailbox> frames, nlohmann::json world_plan);
  ~DashboardServer();
  DashboardServer(const DashboardServer&) = delete;
  DashboardServer& operator=(const DashboardServer&) = delete;

  // Reads the token file (creating it when missing) and binds the port; throws ServerError.
  void Bind();
  void Start();
  // Ends the event streams and frame polls, then the listener and its workers. Idempotent.
  void Stop();
  // For Server::SetEventObserver: the public streams go to the pages' event streams.
  void OnEvent(const Event& event);

  int port() const { return bound_port_; }
  std::string url() const;
  nlohmann::json Status() const;  // for the daemon's `status`
  const Heartbeat& heartbeat() const { return listener_.heartbeat(); }

 private:
  void Routes();
  // Runs one command through the command server and waits for its reply (a JSON object).
  nlohmann::json Run(const std::string& cmd, nlohmann::json args);
  nlohmann::json UsageJson();

  DashboardOptions options_;
  Server& commands_;
  const MapStore& map_;
  const nlohmann::json world_plan_;
  std::unique_ptr<httplib::Server> http_;
  EventFanout fanout_;
  DashboardFrames frames_;
  std::atomic<int> frame_polls_{0};
  std::atomic<uint64_t> refused_{0};  // moving commands without the right token
  std::atomic<uint64_t> next_request_id_{1};
  int bound_port_ = 0;
  bool bound_ = false;
  std::atomic<bool> in_listen_{false};
  std::mutex usage_mutex_;
  std::optional<std::pair<double, double>> last_usage_;  // guarded: (wall s, cpu s) of the last sample
  LoopThread listener_{"dashboard"};
};

// The floor plan of a simulated world for the page: walls and obstacles, posters, named spots.
nlohmann::json WorldPlanJson(const drivers::sim::World& world);

}  // namespace robotd
