// One request line (daemon/protocol.h ParseRequest) and its arguments checked against the
// command's declared types (daemon/command_registry.h Dispatch): every line gets exactly one
// reply line of valid JSON carrying the request's id, and a handler only sees arguments of the
// declared types.
#include <cstdlib>
#include <string>
#include <string_view>
#include <variant>

#include "daemon/command_registry.h"
#include "daemon/protocol.h"

namespace {

using robotd::ArgSpec;
using robotd::ArgType;
using robotd::CommandContext;
using robotd::protocol::Json;

const robotd::CommandRegistry& Registry() {
  static const robotd::CommandRegistry registry = [] {
    robotd::CommandRegistry made;
    const std::vector<ArgSpec> specs = {{"s", ArgType::kString, true, ""},     {"n", ArgType::kNumber, false, ""},
                                        {"i", ArgType::kInteger, false, ""},   {"b", ArgType::kBool, false, ""},
                                        {"l", ArgType::kStringList, false, ""}, {"o", ArgType::kObject, false, ""}};
    made.Register("typed", "", specs, [specs](const CommandContext&, const Json& args) {
      for (const ArgSpec& spec : specs) {
        if (args.contains(spec.name) && !robotd::HasArgType(args[spec.name], spec.type)) std::abort();
      }
      if (!args.contains("s")) std::abort();
      return args;
    });
    made.Register("none", "", {}, [](const CommandContext&, const Json& args) {
      if (!args.empty()) std::abort();
      return Json("ok");
    });
    made.Register("throws", "", {{"what", ArgType::kString, false, ""}}, [](const CommandContext&, const Json& args) -> Json {
      if (args.contains("what")) throw robotd::protocol::CommandError(robotd::protocol::kNotFound, args["what"].get<std::string>());
      throw std::runtime_error("handler failed");
    });
    return made;
  }();
  return registry;
}

void CheckReply(const std::string& reply, const Json& id) {
  if (reply.empty() || reply.back() != '\n' || reply.find('\n') != reply.size() - 1) std::abort();
  const Json parsed = Json::parse(reply, nullptr, /*allow_exceptions=*/false);
  if (parsed.is_discarded() || !parsed.is_object() || !parsed.contains("ok")) std::abort();
  if (parsed["id"] != id && !(id.is_number_float() && parsed["id"].is_number_float())) std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view line(reinterpret_cast<const char*>(data), size);
  const auto parsed = robotd::protocol::ParseRequest(line);
  if (const auto* error = std::get_if<robotd::protocol::RequestError>(&parsed)) {
    CheckReply(robotd::protocol::ErrorReply(error->id, error->code, error->message), error->id);
    return 0;
  }
  const auto& request = std::get<robotd::protocol::Request>(parsed);
  if (!request.args.is_object()) std::abort();
  CheckReply(Registry().Dispatch(CommandContext{1}, request), request.id);
  return 0;
}
