#include "daemon/command_registry.h"

#include <stdexcept>

namespace robotd {
namespace {

using protocol::Json;

const char* TypeName(ArgType type) {
  switch (type) {
    case ArgType::kString: return "a string";
    case ArgType::kNumber: return "a number";
    case ArgType::kInteger: return "an integer";
    case ArgType::kBool: return "a boolean";
    case ArgType::kStringList: return "an array of strings";
    case ArgType::kObject: return "an object";
  }
  return "?";
}

}  // namespace

bool HasArgType(const Json& value, ArgType type) {
  switch (type) {
    case ArgType::kString: return value.is_string();
    case ArgType::kNumber: return value.is_number();
    case ArgType::kInteger: return value.is_number_integer();
    case ArgType::kBool: return value.is_boolean();
    case ArgType::kObject: return value.is_object();
    case ArgType::kStringList:
      if (!value.is_array()) return false;
      for (const auto& element : value) {
        if (!element.is_string()) return false;
      }
      return true;
  }
  return false;
}

void CommandRegistry::Register(std::string name, std::string help, std::vector<ArgSpec> args,
                               CommandHandler handler) {
  if (!commands_.emplace(std::move(name), Command{std::move(help), std::move(args), std::move(handler)}).second) {
    throw std::logic_error("command registered twice");
  }
}

std::string CommandRegistry::Dispatch(const CommandContext& context, const protocol::Request& request) const {
  const auto found = commands_.find(request.cmd);
  if (found == commands_.end()) {
    return protocol::ErrorReply(request.id, protocol::kUnknownCommand,
                                "unknown command \"" + request.cmd + "\" (try \"help\")");
  }
  const Command& command = found->second;
  for (const auto& [key, value] : request.args.items()) {
    bool known = false;
    for (const ArgSpec& spec : command.args) known = known || spec.name == key;
    if (!known) {
      std::string names;
      for (const ArgSpec& spec : command.args) names += (names.empty() ? "" : ", ") + spec.name;
      return protocol::ErrorReply(request.id, protocol::kInvalidArgs,
                                  request.cmd + ": unknown argument \"" + key + "\"" +
                                      (names.empty() ? " (takes none)" : " (takes: " + names + ")"));
    }
  }
  for (const ArgSpec& spec : command.args) {
    if (!request.args.contains(spec.name)) {
      if (spec.required) {
        return protocol::ErrorReply(request.id, protocol::kInvalidArgs,
                                    request.cmd + ": missing argument \"" + spec.name + "\" (" + TypeName(spec.type) + ")");
      }
      continue;
    }
    if (!HasArgType(request.args[spec.name], spec.type)) {
      return protocol::ErrorReply(request.id, protocol::kInvalidArgs,
                                  request.cmd + ": argument \"" + spec.name + "\" must be " + TypeName(spec.type));
    }
  }
  try {
    return protocol::OkReply(request.id, command.handler(context, request.args));
  } catch (const protocol::CommandError& error) {
    return protocol::ErrorReply(request.id, error.code(), error.what());
  } catch (const std::exception& error) {
    return protocol::ErrorReply(request.id, protocol::kInternal, request.cmd + ": " + error.what());
  }
}

Json CommandRegistry::Describe() const {
  Json list = Json::array();
  for (const auto& [name, command] : commands_) {
    Json args = Json::array();
    for (const ArgSpec& spec : command.args) {
      args.push_back({{"name", spec.name}, {"type", TypeName(spec.type)}, {"required", spec.required}, {"help", spec.help}});
    }
    list.push_back({{"cmd", name}, {"help", command.help}, {"args", args}});
  }
  return list;
}

}  // namespace robotd
