#pragma once
// The command socket: a Unix-domain stream socket speaking newline-delimited JSON, served by one
// thread with poll(). Commands run on this thread (they must be quick; long work such as `goto`
// is handed to its own thread and reports back through the EventHub).
#include <atomic>
#include <cstdint>
#include <deque>
#include <filesystem>
#include <functional>
#include <future>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "core/loop_thread.h"
#include "daemon/command_registry.h"
#include "daemon/event_hub.h"
#include "daemon/line_framer.h"

namespace robotd {

struct ServerOptions {
  std::filesystem::path socket_path;  // mode 0660: the service's user and group control the robot
  // A second socket (none when empty), mode 0666, on which only read-only commands run (status,
  // subscriptions, *.status, map.list...; docs/security.md): for monitors that must not move
  // anything. Its directory must let them in.
  std::filesystem::path read_only_socket_path;
  size_t max_line_bytes = 64 * 1024;     // longest request line; longer ones get line_too_long
  size_t max_clients = 64;               // more are told "busy" and closed
  size_t max_event_backlog_bytes = 1 << 20;  // a client this far behind misses events (counted)
  size_t max_backlog_bytes = 8 << 20;    // a client this far behind is disconnected

  // Throws std::invalid_argument naming the field (core/options_check.h).
  void Check() const;
};

class ServerError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class Server {
 public:
  Server(ServerOptions options, const CommandRegistry& commands, EventHub& events);
  ~Server();
  Server(const Server&) = delete;
  Server& operator=(const Server&) = delete;

  // Creates the socket (mode 0660) and the read-only one, if configured (0666); throws
  // ServerError when a path is unusable or another daemon listens there. A stale socket file
  // from a crashed daemon is replaced. A socket directory that does not exist is created 0750
  // (0755 for the read-only socket's).
  void Bind();
  void Start();
  // Sends what is queued (briefly), closes every client, removes the socket file.
  void Stop();

  // Runs a request on the server thread, as if a socket client with id `context.client_id` had
  // sent it (another front end, the dashboard, uses the very same command handlers); the future
  // holds the reply line. At most kMaxForeignRequests wait at a time: beyond that the reply is
  // `busy` at once. Thread-safe; after Stop() the reply is `busy` too.
  static constexpr size_t kMaxForeignRequests = 16;
  std::future<std::string> Execute(CommandContext context, protocol::Request request);
  // Sees every event the server delivers (on the server thread, once per event, after the
  // socket clients got it). Set before Start(); it must be quick and must not block.
  void SetEventObserver(std::function<void(const Event&)> observer) { event_observer_ = std::move(observer); }

  // Called by command handlers, on the server thread.
  void Subscribe(uint64_t client_id, const std::vector<std::string>& streams);
  void Unsubscribe(uint64_t client_id, const std::vector<std::string>& streams);

  size_t client_count() const { return client_count_.load(); }
  uint64_t requests_served() const { return requests_.load(); }
  // Events not delivered because the client was max_event_backlog_bytes behind (all clients).
  uint64_t events_missed() const { return events_missed_.load(std::memory_order_relaxed); }
  const Heartbeat& heartbeat() const { return loop_.heartbeat(); }
  const std::filesystem::path& socket_path() const { return options_.socket_path; }

 private:
  struct Client {
    int fd = -1;
    bool read_only = false;  // connected through the read-only socket
    LineFramer framer;
    std::string outbox;
    std::set<std::string> streams;
    uint64_t events_dropped = 0;
    bool closing = false;  // close once the outbox is sent
  };

  void Step();           // one poll() round
  void FlushAndClose();  // when the loop ends
  void Accept(int listen_fd, bool read_only);
  void ReadFrom(uint64_t id, Client& client);
  void WriteTo(Client& client);
  void DeliverEvents();
  void CloseClient(uint64_t id);
  void RunForeignRequests();

  struct ForeignRequest {
    CommandContext context;
    protocol::Request request;
    std::promise<std::string> reply;
  };

  ServerOptions options_;
  const CommandRegistry& commands_;
  EventHub& events_;
  int listen_fd_ = -1;
  int read_only_fd_ = -1;
  int wake_fd_ = -1;
  std::map<uint64_t, std::unique_ptr<Client>> clients_;
  uint64_t next_client_id_ = 1;
  std::atomic<size_t> client_count_{0};
  std::atomic<uint64_t> requests_{0};
  std::atomic<uint64_t> events_missed_{0};
  std::function<void(const Event&)> event_observer_;
  std::mutex foreign_mutex_;
  std::deque<ForeignRequest> foreign_;  // guarded by foreign_mutex_
  bool accepting_foreign_ = false;      // guarded by foreign_mutex_: between Start() and Stop()
  LoopThread loop_{"server"};
};

}  // namespace robotd
