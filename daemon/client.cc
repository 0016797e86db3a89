#include "daemon/client.h"

#include <poll.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace robotd {

Client::Client(const std::filesystem::path& socket_path) {
  sockaddr_un address{};
  address.sun_family = AF_UNIX;
  if (socket_path.native().size() >= sizeof(address.sun_path)) throw ClientError("socket path too long: " + socket_path.string());
  std::memcpy(address.sun_path, socket_path.c_str(), socket_path.native().size() + 1);
  fd_ = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (fd_ < 0) throw ClientError(std::string("socket(): ") + std::strerror(errno));
  if (::connect(fd_, reinterpret_cast<const sockaddr*>(&address), sizeof(address)) != 0) {
    const std::string error = std::strerror(errno);
    ::close(fd_);
    fd_ = -1;
    throw ClientError("cannot connect to robotd at " + socket_path.string() + ": " + error +
                      " (is the daemon running? set --socket or ROBOTD_SOCKET)");
  }
}

Client::~Client() {
  if (fd_ >= 0) ::close(fd_);
}

void Client::SendRaw(const std::string& bytes) {
  size_t sent = 0;
  while (sent < bytes.size()) {
    const ssize_t n = ::send(fd_, bytes.data() + sent, bytes.size() - sent, MSG_NOSIGNAL);
    if (n < 0) {
      if (errno == EINTR) continue;
      throw ClientError(std::string("send failed: ") + std::strerror(errno));
    }
    sent += static_cast<size_t>(n);
  }
}

std::optional<std::string> Client::ReadLine(std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  for (;;) {
    const size_t newline = buffer_.find('\n');
    if (newline != std::string::npos) {
      std::string line = buffer_.substr(0, newline);
      buffer_.erase(0, newline + 1);
      return line;
    }
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
    if (left.count() <= 0) return std::nullopt;
    pollfd pfd{fd_, POLLIN, 0};
    const int ready = ::poll(&pfd, 1, static_cast<int>(left.count()));
    if (ready < 0 && errno == EINTR) continue;
    if (ready <= 0) continue;
    char chunk[8192];
    const ssize_t n = ::recv(fd_, chunk, sizeof(chunk), 0);
    if (n == 0) throw ClientError("robotd closed the connection");
    if (n < 0) {
      if (errno == EINTR || errno == EAGAIN) continue;
      throw ClientError(std::string("recv failed: ") + std::strerror(errno));
    }
    buffer_.append(chunk, static_cast<size_t>(n));
  }
}

std::optional<protocol::Json> Client::NextMessage(std::chrono::milliseconds timeout) {
  if (!pending_.empty()) {
    protocol::Json message = std::move(pending_.front());
    pending_.erase(pending_.begin());
    return message;
  }
  std::optional<std::string> line = ReadLine(timeout);
  if (!line) return std::nullopt;
  protocol::Json message = protocol::Json::parse(*line, nullptr, false);
  if (message.is_discarded()) throw ClientError("robotd sent a line that is not JSON: " + *line);
  return message;
}

protocol::Json Client::Call(const std::string& cmd, const protocol::Json& args, std::chrono::milliseconds timeout) {
  const uint64_t id = next_id_++;
  SendRaw(protocol::Json{{"id", id}, {"cmd", cmd}, {"args", args}}.dump() + "\n");
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  for (;;) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
    std::optional<std::string> line = ReadLine(std::max(left, std::chrono::milliseconds(0)));
    if (!line) throw ClientError("no reply to \"" + cmd + "\" within " + std::to_string(timeout.count()) + " ms");
    protocol::Json message = protocol::Json::parse(*line, nullptr, false);
    if (message.is_discarded()) throw ClientError("robotd sent a line that is not JSON: " + *line);
    if (message.contains("id") && message["id"] == id) return message;
    pending_.push_back(std::move(message));
  }
}

}  // namespace robotd
