#pragma once
// The wire protocol (docs/protocol.md): newline-delimited JSON over a Unix socket.
//   request  {"id": <any JSON scalar>, "cmd": "<name>", "args": {...}}
//   reply    {"id": ..., "ok": true, "result": ...}
//         or {"id": ..., "ok": false, "error": {"code": "...", "message": "..."}}
//   event    {"event": "<stream>", "data": {...}}
#include <nlohmann/json.hpp>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "core/coded_error.h"

namespace robotd::protocol {

using Json = nlohmann::json;

// Error codes a client can branch on.
inline constexpr const char* kParseError = "parse_error";          // the line is not JSON
inline constexpr const char* kInvalidRequest = "invalid_request";  // JSON, but not a request object
inline constexpr const char* kLineTooLong = "line_too_long";
inline constexpr const char* kUnknownCommand = "unknown_command";
inline constexpr const char* kInvalidArgs = "invalid_args";
inline constexpr const char* kNotAllowed = "not_allowed";
inline constexpr const char* kNotFound = "not_found";
inline constexpr const char* kBusy = "busy";
inline constexpr const char* kDeviceError = "device_error";
inline constexpr const char* kInternal = "internal";

// The event streams a client can subscribe to (the "event" field of an event line).
inline constexpr const char* kStatsStream = "stats";            // scheduler and server statistics
inline constexpr const char* kNavStream = "nav";                // the progress of `goto` goals
inline constexpr const char* kDetectionsStream = "detections";  // recognized objects
const std::vector<std::string>& StreamNames();

// A request that failed with a code from the list above; the server turns it into an error reply.
class CommandError : public CodedError {
 public:
  using CodedError::CodedError;
};

struct Request {
  Json id;          // echoed in the reply; null when the client sent none
  std::string cmd;
  Json args;        // always an object
};

// Parses one line; throws CommandError (kParseError / kInvalidRequest) with `id` recovered when
// possible, so even a bad request gets a reply the client can match.
struct RequestError {
  Json id;
  std::string code;
  std::string message;
};
std::variant<Request, RequestError> ParseRequest(std::string_view line);

std::string OkReply(const Json& id, const Json& result);
std::string ErrorReply(const Json& id, std::string_view code, std::string_view message);
std::string EventMessage(std::string_view stream, const Json& data);

}  // namespace robotd::protocol
