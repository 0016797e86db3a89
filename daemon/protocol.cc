#include "daemon/protocol.h"

namespace robotd::protocol {

const std::vector<std::string>& StreamNames() {
  static const std::vector<std::string> names = {kStatsStream, kNavStream, kDetectionsStream};
  return names;
}

std::variant<Request, RequestError> ParseRequest(std::string_view line) {
  Json message = Json::parse(line.begin(), line.end(), nullptr, /*allow_exceptions=*/false);
  if (message.is_discarded()) return RequestError{nullptr, kParseError, "request is not valid JSON"};
  if (!message.is_object()) return RequestError{nullptr, kInvalidRequest, "request must be a JSON object"};
  Json id = message.contains("id") ? message["id"] : Json(nullptr);
  if (!id.is_null() && !id.is_string() && !id.is_number()) {
    return RequestError{nullptr, kInvalidRequest, "\"id\" must be a string or a number"};
  }
  for (const auto& [key, value] : message.items()) {
    if (key != "id" && key != "cmd" && key != "args") {
      return RequestError{id, kInvalidRequest, "unknown request field \"" + key + "\" (expected id, cmd, args)"};
    }
  }
  if (!message.contains("cmd") || !message["cmd"].is_string()) {
    return RequestError{id, kInvalidRequest, "request needs a string field \"cmd\""};
  }
  Request request{id, message["cmd"].get<std::string>(), Json::object()};
  if (message.contains("args") && !message["args"].is_null()) {
    if (!message["args"].is_object()) return RequestError{id, kInvalidRequest, "\"args\" must be an object"};
    request.args = message["args"];
  }
  return request;
}

namespace {
// Replies must always be one line of valid UTF-8 JSON, whatever a handler put in a message.
std::string Dump(const Json& value) { return value.dump(-1, ' ', false, Json::error_handler_t::replace) + "\n"; }
}  // namespace

std::string OkReply(const Json& id, const Json& result) {
  return Dump(Json{{"id", id}, {"ok", true}, {"result", result}});
}

std::string ErrorReply(const Json& id, std::string_view code, std::string_view message) {
  return Dump(Json{{"id", id}, {"ok", false}, {"error", {{"code", code}, {"message", message}}}});
}

std::string EventMessage(std::string_view stream, const Json& data) {
  return Dump(Json{{"event", stream}, {"data", data}});
}

}  // namespace robotd::protocol
