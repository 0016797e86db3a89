#include "daemon/server.h"

#include <fcntl.h>
#include <poll.h>
#include <sys/eventfd.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>

#include "core/logging.h"
#include "core/options_check.h"

namespace robotd {
namespace {

sockaddr_un MakeAddress(const std::filesystem::path& path) {
  sockaddr_un address{};
  address.sun_family = AF_UNIX;
  if (path.native().size() >= sizeof(address.sun_path)) {
    throw ServerError("socket path too long (max " + std::to_string(sizeof(address.sun_path) - 1) +
                      " bytes): " + path.string());
  }
  std::memcpy(address.sun_path, path.c_str(), path.native().size() + 1);
  return address;
}

std::string ErrnoText() { return std::strerror(errno); }

}  // namespace

void ServerOptions::Check() const {
  OptionsCheck("ServerOptions")
      .NotEmpty("socket_path", socket_path.native())
      .InRange("max_line_bytes", static_cast<double>(max_line_bytes), 256, 16 << 20)
      .InRange("max_clients", static_cast<double>(max_clients), 1, 4096)
      .Positive("max_event_backlog_bytes", static_cast<double>(max_event_backlog_bytes))
      .AtLeast("max_backlog_bytes", static_cast<double>(max_backlog_bytes),
               static_cast<double>(max_event_backlog_bytes))
      .That(read_only_socket_path.empty() || read_only_socket_path != socket_path, "read_only_socket_path",
            "must differ from socket_path");
}

Server::Server(ServerOptions options, const CommandRegistry& commands, EventHub& events)
    : options_(std::move(options)), commands_(commands), events_(events) {
  options_.Check();
  // poll() waits outside the loop's WaitFor: a write to the eventfd interrupts it.
  loop_.SetWakeHook([this] {
    if (wake_fd_ < 0) return;
    const uint64_t one = 1;
    [[maybe_unused]] ssize_t n = ::write(wake_fd_, &one, sizeof(one));
  });
}

Server::~Server() {
  Stop();
  if (wake_fd_ >= 0) ::close(wake_fd_);
}

namespace {

// Binds and listens on a Unix socket at `path` with permissions `mode`; returns the fd.
int BindSocket(const std::filesystem::path& path, mode_t mode, mode_t directory_mode) {
  const sockaddr_un address = MakeAddress(path);
  std::error_code ec;
  if (path.has_parent_path() && !std::filesystem::exists(path.parent_path(), ec)) {
    std::filesystem::create_directories(path.parent_path(), ec);
    if (ec) throw ServerError("cannot create socket directory " + path.parent_path().string() + ": " + ec.message());
    if (::chmod(path.parent_path().c_str(), directory_mode) != 0) {
      throw ServerError("cannot set the mode of socket directory " + path.parent_path().string() + ": " + ErrnoText());
    }
  }
  struct stat st {};
  if (::lstat(path.c_str(), &st) == 0) {
    if (!S_ISSOCK(st.st_mode)) throw ServerError(path.string() + " exists and is not a socket; not replacing it");
    const int probe = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
    const bool alive = probe >= 0 && ::connect(probe, reinterpret_cast<const sockaddr*>(&address), sizeof(address)) == 0;
    if (probe >= 0) ::close(probe);
    if (alive) throw ServerError("another daemon is already listening on " + path.string());
    ::unlink(path.c_str());  // stale: left by a daemon that did not shut down cleanly
  }
  const int fd = ::socket(AF_UNIX, SOCK_STREAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (fd < 0) throw ServerError("socket(): " + ErrnoText());
  auto fail = [&](const std::string& what) {
    const std::string error = what + ErrnoText();
    ::close(fd);
    throw ServerError(error);
  };
  if (::bind(fd, reinterpret_cast<const sockaddr*>(&address), sizeof(address)) != 0) {
    fail("cannot bind " + path.string() + ": ");
  }
  // Connecting needs write permission on the socket file: the mode is the access control.
  if (::chmod(path.c_str(), mode) != 0) {
    ::unlink(path.c_str());
    fail("cannot set the mode of " + path.string() + ": ");
  }
  if (::listen(fd, 64) != 0) fail("listen() on " + path.string() + ": ");
  return fd;
}

// Closes a listening socket of ours (if open) and removes its file.
void CloseListening(int& fd, const std::filesystem::path& path) {
  if (fd < 0) return;
  ::close(fd);
  fd = -1;
  ::unlink(path.c_str());
}

}  // namespace

void Server::Bind() {
  listen_fd_ = BindSocket(options_.socket_path, 0660, 0750);
  if (!options_.read_only_socket_path.empty()) {
    try {
      read_only_fd_ = BindSocket(options_.read_only_socket_path, 0666, 0755);
    } catch (...) {
      CloseListening(listen_fd_, options_.socket_path);
      throw;
    }
  }
  wake_fd_ = ::eventfd(0, EFD_NONBLOCK | EFD_CLOEXEC);
  if (wake_fd_ < 0) throw ServerError("eventfd(): " + ErrnoText());
  events_.SetWakeFd(wake_fd_);
  Logger("server")->info("listening on {}", options_.socket_path.string());
  if (read_only_fd_ >= 0) Logger("server")->info("read-only socket on {}", options_.read_only_socket_path.string());
}

void Server::Start() {
  if (listen_fd_ < 0) throw std::logic_error("Server::Start before Bind");
  {
    std::lock_guard lock(foreign_mutex_);
    accepting_foreign_ = true;
  }
  loop_.Start([this] { Step(); }, [this] { FlushAndClose(); });
}

void Server::Stop() {
  {
    std::lock_guard lock(foreign_mutex_);
    accepting_foreign_ = false;
  }
  loop_.Stop();
  RunForeignRequests();  // none is left waiting: they get `busy` now that the loop has ended
  events_.SetWakeFd(-1);
  CloseListening(listen_fd_, options_.socket_path);
  CloseListening(read_only_fd_, options_.read_only_socket_path);
}

void Server::Step() {
  constexpr size_t kFixedFds = 3;  // the wake-up eventfd and the two listening sockets
  std::vector<pollfd> fds;
  std::vector<uint64_t> ids;
  {
    fds.push_back({wake_fd_, POLLIN, 0});
    fds.push_back({listen_fd_, POLLIN, 0});
    fds.push_back({read_only_fd_, POLLIN, 0});  // a negative fd is ignored by poll()
    for (auto& [id, client] : clients_) {
      short wanted = client->closing ? 0 : POLLIN;
      if (!client->outbox.empty()) wanted |= POLLOUT;
      fds.push_back({client->fd, wanted, 0});
      ids.push_back(id);
    }
    // The timeout only bounds how stale the heartbeat can get; events wake the loop at once.
    const int ready = ::poll(fds.data(), fds.size(), 250);
    if (ready < 0) {
      if (errno != EINTR) Logger("server")->error("poll failed: {}", ErrnoText());
      return;
    }
    if (fds[0].revents & POLLIN) {
      uint64_t count;
      [[maybe_unused]] ssize_t n = ::read(wake_fd_, &count, sizeof(count));
    }
    DeliverEvents();
    RunForeignRequests();
    if (fds[1].revents & POLLIN) Accept(listen_fd_, false);
    if (fds[2].revents & POLLIN) Accept(read_only_fd_, true);
    for (size_t i = 0; i < ids.size(); ++i) {
      auto found = clients_.find(ids[i]);
      if (found == clients_.end()) continue;
      Client& client = *found->second;
      const short revents = fds[i + kFixedFds].revents;
      if (revents & (POLLIN | POLLHUP | POLLERR)) ReadFrom(ids[i], client);
      found = clients_.find(ids[i]);
      if (found == clients_.end()) continue;
      if (!client.outbox.empty() && (revents & POLLOUT)) WriteTo(client);
      if (client.fd < 0 || (client.closing && client.outbox.empty())) CloseClient(ids[i]);
    }
  }
}

void Server::FlushAndClose() {
  // Flush what is queued (the reply to `shutdown`, final events) for a short while, then close.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(200);
  DeliverEvents();
  for (auto& [id, client] : clients_) {
    while (client->fd >= 0 && !client->outbox.empty() && std::chrono::steady_clock::now() < deadline) {
      pollfd pfd{client->fd, POLLOUT, 0};
      if (::poll(&pfd, 1, 20) > 0) WriteTo(*client);
    }
  }
  while (!clients_.empty()) CloseClient(clients_.begin()->first);
}

void Server::Accept(int listen_fd, bool read_only) {
  auto log = Logger("server");
  for (;;) {
    const int fd = ::accept4(listen_fd, nullptr, nullptr, SOCK_NONBLOCK | SOCK_CLOEXEC);
    if (fd < 0) {
      if (errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR) log->warn("accept failed: {}", ErrnoText());
      return;
    }
    if (clients_.size() >= options_.max_clients) {
      const std::string reply = protocol::ErrorReply(nullptr, protocol::kBusy,
                                                     "too many clients (max " + std::to_string(options_.max_clients) + ")");
      [[maybe_unused]] ssize_t n = ::send(fd, reply.data(), reply.size(), MSG_NOSIGNAL);
      ::close(fd);
      log->warn("refused a client: {} already connected", clients_.size());
      continue;
    }
    const uint64_t id = next_client_id_++;
    auto client = std::make_unique<Client>(Client{fd, read_only, LineFramer(options_.max_line_bytes), {}, {}, 0, false});
    clients_.emplace(id, std::move(client));
    client_count_.store(clients_.size());
    log->debug("client {} connected{}", id, read_only ? " (read-only socket)" : "");
  }
}

void Server::ReadFrom(uint64_t id, Client& client) {
  // One read per poll round: a client that pipelines without pause takes its turn like the others
  // (poll reports the rest of its input next round; reading until it stopped held every other
  // client for up to a second in the load test), and the replies its requests produced are sent
  // before its backlog is judged, so only a client that does not read is taken for one.
  char buffer[16384];
  ssize_t n;
  do {
    n = ::recv(client.fd, buffer, sizeof(buffer), 0);
  } while (n < 0 && errno == EINTR);
  if (n == 0) {
    client.closing = true;  // peer closed its side; a half-line it left is discarded
    return;
  }
  if (n < 0) {
    if (errno != EAGAIN && errno != EWOULDBLOCK) client.closing = true;
    return;
  }
  for (LineFramer::Line& line : client.framer.Feed(std::string_view(buffer, static_cast<size_t>(n)))) {
    requests_.fetch_add(1);
    if (line.too_long) {
      client.outbox += protocol::ErrorReply(nullptr, protocol::kLineTooLong,
                                            "request line exceeds " + std::to_string(options_.max_line_bytes) + " bytes");
      continue;
    }
    auto parsed = protocol::ParseRequest(line.text);
    if (auto* error = std::get_if<protocol::RequestError>(&parsed)) {
      client.outbox += protocol::ErrorReply(error->id, error->code, error->message);
      continue;
    }
    client.outbox += commands_.Dispatch(CommandContext{id, client.read_only}, std::get<protocol::Request>(parsed));
  }
  if (!client.outbox.empty()) WriteTo(client);
  if (client.fd >= 0 && client.outbox.size() > options_.max_backlog_bytes) {
    Logger("server")->warn("client {} does not read its replies; disconnecting", id);
    ::close(client.fd);
    client.fd = -1;
  }
}

void Server::WriteTo(Client& client) {
  while (!client.outbox.empty()) {
    const ssize_t n = ::send(client.fd, client.outbox.data(), client.outbox.size(), MSG_NOSIGNAL);
    if (n < 0) {
      if (errno == EINTR) continue;
      if (errno != EAGAIN && errno != EWOULDBLOCK) {
        client.outbox.clear();
        client.closing = true;
      }
      return;
    }
    client.outbox.erase(0, static_cast<size_t>(n));
  }
}

void Server::DeliverEvents() {
  for (Event& event : events_.Drain()) {
    std::string message;
    for (auto& [id, client] : clients_) {
      if (client->closing || client->fd < 0) continue;
      if (event.target_client != id && !client->streams.contains(event.stream)) continue;
      if (client->outbox.size() > options_.max_event_backlog_bytes) {
        ++client->events_dropped;
        events_missed_.fetch_add(1, std::memory_order_relaxed);
        continue;
      }
      if (message.empty()) message = protocol::EventMessage(event.stream, event.data);
      client->outbox += message;
      WriteTo(*client);
    }
    if (event_observer_) event_observer_(event);
  }
}

std::future<std::string> Server::Execute(CommandContext context, protocol::Request request) {
  std::promise<std::string> reply;
  std::future<std::string> future = reply.get_future();
  {
    std::lock_guard lock(foreign_mutex_);
    if (accepting_foreign_ && foreign_.size() < kMaxForeignRequests) {
      foreign_.push_back(ForeignRequest{context, std::move(request), std::move(reply)});
      loop_.Wake();
      return future;
    }
  }
  reply.set_value(protocol::ErrorReply(request.id, protocol::kBusy,
                                       "the command server is not running or has too many requests waiting"));
  return future;
}

void Server::RunForeignRequests() {
  std::deque<ForeignRequest> requests;
  bool running;
  {
    std::lock_guard lock(foreign_mutex_);
    requests.swap(foreign_);
    running = accepting_foreign_ && loop_.running();
  }
  for (ForeignRequest& foreign : requests) {
    requests_.fetch_add(1);
    if (!running) {
      foreign.reply.set_value(protocol::ErrorReply(foreign.request.id, protocol::kBusy, "the daemon is stopping"));
      continue;
    }
    foreign.reply.set_value(commands_.Dispatch(foreign.context, foreign.request));
  }
}

void Server::CloseClient(uint64_t id) {
  auto found = clients_.find(id);
  if (found == clients_.end()) return;
  if (found->second->fd >= 0) ::close(found->second->fd);
  if (found->second->events_dropped > 0) {
    Logger("server")->info("client {} missed {} events (too slow)", id, found->second->events_dropped);
  }
  clients_.erase(found);
  client_count_.store(clients_.size());
  Logger("server")->debug("client {} disconnected", id);
}

void Server::Subscribe(uint64_t client_id, const std::vector<std::string>& streams) {
  auto found = clients_.find(client_id);
  if (found == clients_.end()) return;
  found->second->streams.insert(streams.begin(), streams.end());
}

void Server::Unsubscribe(uint64_t client_id, const std::vector<std::string>& streams) {
  auto found = clients_.find(client_id);
  if (found == clients_.end()) return;
  for (const auto& stream : streams) found->second->streams.erase(stream);
}

}  // namespace robotd
