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

// What a command does, for who may run it (docs/security.md):
// - kRead: reports only; nothing moves, nothing stored changes. The only kind a read-only
//   connection may run.
// - kStop: stops motion or a goal (base.stop, ptu.halt, cancel). The allow list cannot remove
//   these: a client that may talk to the daemon may always stop the robot.
// - kControl: moves hardware, starts goals, changes stored data or the daemon (the default, so
//   that a command registered without thought is not runnable from a read-only connection).
enum class CommandAccess { kRead, kStop, kControl };

// Who sent a request: handlers use it to address events (goal feedback) to the sender.
struct CommandContext {
  uint64_t client_id = 0;
  bool read_only = false;  // came in on the read-only socket: only kRead commands run
};

// Limits on the arguments of any command, checked before a handler runs (a request line is
// bounded by the server's max_line_bytes; these bound what one argument can make a handler do).
inline constexpr size_t kMaxStringArgBytes = 4096;  // a node name, a path, a spot
inline constexpr size_t kMaxListArgItems = 64;      // e.g. the streams of one subscribe

using CommandHandler = std::function<protocol::Json(const CommandContext&, const protocol::Json& args)>;

class CommandRegistry {
 public:
  void Register(std::string name, std::string help, std::vector<ArgSpec> args, CommandHandler handler,
                CommandAccess access = CommandAccess::kControl);
  // Which commands may run at all ([daemon] allowed_commands): each entry is a command name, a
  // prefix such as "map.*", or "*" (everything, the default). `help`, `status` and the kStop
  // commands are always allowed. Throws std::invalid_argument naming an entry that matches no
  // registered command (a typo would otherwise silently allow or deny nothing); call it after
  // every command is registered.
  void SetAllowed(const std::vector<std::string>& patterns);
  // Checks access, then arguments, then runs; returns the reply line. A command the allow list
  // or a read-only connection refuses is `not_allowed` and its handler does not run. Handler
  // exceptions become error replies: a CommandError keeps its code, anything else is "internal"
  // with its message.
  std::string Dispatch(const CommandContext& context, const protocol::Request& request) const;
  // Name, help and arguments of every command (the `help` command's result).
  protocol::Json Describe() const;

 private:
  struct Command {
    std::string help;
    std::vector<ArgSpec> args;
    CommandHandler handler;
    CommandAccess access = CommandAccess::kControl;
    bool allowed = true;  // by the allow list
  };
  // An error reply when `context` may not run the command, else "".
  std::string AccessError(const CommandContext& context, const protocol::Request& request,
                          const Command& command) const;
  // An error reply when an argument breaks a limit (kMaxStringArgBytes...), else "".
  std::string LimitError(const protocol::Request& request) const;

  std::map<std::string, Command> commands_;
};

}  // namespace robotd
