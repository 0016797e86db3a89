#pragma once
// Commands by name, each with the arguments it takes. Arguments are checked before the handler
// runs: a missing required argument, an unknown one or one of the wrong type is an invalid_args
// error naming the argument, so handlers only see well-typed input.
#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "daemon/protocol.h"

namespace robotd {

enum class ArgType { kString, kNumber, kInteger, kBool, kStringList, kObject };
// Whether `value` is of `type` (a kStringList is an array of strings only).
bool HasArgType(const protocol::Json& value, ArgType type);

struct ArgSpec {
  std::string name;
  ArgType type;
  bool required = false;
  std::string help;  // one line, for `help` and docs
};

// Who sent a request: handlers use it to address events (goal feedback) to the sender.
struct CommandContext {
  uint64_t client_id = 0;
};

using CommandHandler = std::function<protocol::Json(const CommandContext&, const protocol::Json& args)>;

class CommandRegistry {
 public:
  void Register(std::string name, std::string help, std::vector<ArgSpec> args, CommandHandler handler);
  // Validates and runs; returns the reply line. Handler exceptions become error replies: a
  // CommandError keeps its code, anything else is "internal" with its message.
  std::string Dispatch(const CommandContext& context, const protocol::Request& request) const;
  // Name, help and arguments of every command (the `help` command's result).
  protocol::Json Describe() const;

 private:
  struct Command {
    std::string help;
    std::vector<ArgSpec> args;
    CommandHandler handler;
  };
  std::map<std::string, Command> commands_;
};

}  // namespace robotd
