#include "daemon/command_registry.h"

#include <algorithm>
#include <stdexcept>

#include "core/enum_names.h"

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

constexpr EnumName<CommandAccess> kAccessNames[] = {
    {CommandAccess::kRead, "read"},
    {CommandAccess::kStop, "stop"},
    {CommandAccess::kControl, "control"},
};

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
                               CommandHandler handler, CommandAccess access) {
  Command command{std::move(help), std::move(args), std::move(handler), access, true};
  if (!commands_.emplace(std::move(name), std::move(command)).second) {
    throw std::logic_error("command registered twice");
  }
}

void CommandRegistry::SetAllowed(const std::vector<std::string>& patterns) {
  auto matches = [](const std::string& pattern, const std::string& name) {
    if (pattern == "*") return true;
    if (pattern.size() >= 2 && pattern.ends_with(".*")) {
      return name.starts_with(std::string_view(pattern).substr(0, pattern.size() - 1));
    }
    return pattern == name;
  };
  for (const std::string& pattern : patterns) {
    bool any = false;
    for (const auto& [name, command] : commands_) any = any || matches(pattern, name);
    if (!any) throw std::invalid_argument("\"" + pattern + "\" matches no command (see `robotctl help`)");
  }
  for (auto& [name, command] : commands_) {
    bool allowed = name == "help" || name == "status" || command.access == CommandAccess::kStop;
    for (const std::string& pattern : patterns) allowed = allowed || matches(pattern, name);
    command.allowed = allowed;
  }
}

std::string CommandRegistry::AccessError(const CommandContext& context, const protocol::Request& request,
                                         const Command& command) const {
  if (!command.allowed) {
    return protocol::ErrorReply(request.id, protocol::kNotAllowed,
                                request.cmd + " is not in this daemon's daemon.allowed_commands");
  }
  if (context.read_only && command.access != CommandAccess::kRead) {
    return protocol::ErrorReply(request.id, protocol::kNotAllowed,
                                request.cmd + " is refused on the read-only socket (it " +
                                    (command.access == CommandAccess::kStop ? "stops the robot or a goal"
                                                                            : "moves the robot or changes its data") +
                                    "); use the daemon's main socket");
  }
  return "";
}

std::string CommandRegistry::LimitError(const protocol::Request& request) const {
  auto too_long = [](const Json& value) {
    return value.is_string() && value.get_ref<const std::string&>().size() > kMaxStringArgBytes;
  };
  auto refuse = [&](const std::string& what) {
    return protocol::ErrorReply(request.id, protocol::kInvalidArgs, request.cmd + ": " + what);
  };
  const std::string longer = " is longer than " + std::to_string(kMaxStringArgBytes) + " bytes";
  for (const auto& [key, value] : request.args.items()) {
    const std::string argument = "argument \"" + key + "\"";
    if (too_long(value)) return refuse(argument + longer);
    if (!value.is_array()) continue;
    if (value.size() > kMaxListArgItems) {
      return refuse(argument + " has more than " + std::to_string(kMaxListArgItems) + " items");
    }
    if (std::any_of(value.begin(), value.end(), too_long)) return refuse("an item of " + argument + longer);
  }
  return "";
}

std::string CommandRegistry::Dispatch(const CommandContext& context, const protocol::Request& request) const {
  const auto found = commands_.find(request.cmd);
  if (found == commands_.end()) {
    return protocol::ErrorReply(request.id, protocol::kUnknownCommand,
                                "unknown command \"" + request.cmd + "\" (try \"help\")");
  }
  const Command& command = found->second;
  if (std::string error = AccessError(context, request, command); !error.empty()) return error;
  if (std::string error = LimitError(request); !error.empty()) return error;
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
    list.push_back({{"cmd", name},
                    {"help", command.help},
                    {"args", args},
                    {"access", NameIn(kAccessNames, command.access, "?")},
                    {"allowed", command.allowed}});
  }
  return list;
}

}  // namespace robotd
