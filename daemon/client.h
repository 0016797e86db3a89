#pragma once
// A blocking client of the daemon's socket, used by robotctl and the end-to-end tests.
#include <chrono>
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>

#include "daemon/protocol.h"

namespace robotd {

class ClientError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class Client {
 public:
  // Throws ClientError when nothing listens at `socket_path`.
  explicit Client(const std::filesystem::path& socket_path);
  ~Client();
  Client(const Client&) = delete;
  Client& operator=(const Client&) = delete;

  // Sends one request and returns the whole reply object ({id, ok, result|error}); events that
  // arrive before the reply are kept for NextMessage(). Throws ClientError on timeout/disconnect.
  protocol::Json Call(const std::string& cmd, const protocol::Json& args, std::chrono::milliseconds timeout);
  // The next message (event or reply) within `timeout`; nullopt on timeout. Throws on disconnect.
  std::optional<protocol::Json> NextMessage(std::chrono::milliseconds timeout);
  void SendRaw(const std::string& bytes);

 private:
  std::optional<std::string> ReadLine(std::chrono::milliseconds timeout);
  int fd_ = -1;
  std::string buffer_;
  std::vector<protocol::Json> pending_;
  uint64_t next_id_ = 1;
};

}  // namespace robotd
