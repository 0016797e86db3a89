#pragma once
// One spdlog logger per subsystem ("daemon", "server", "ptu", ...), all sharing one sink: the
// systemd journal when the process runs under systemd, stderr otherwise.
#include <spdlog/spdlog.h>

#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace robotd {

enum class LogTarget { kAuto, kStderr, kJournal };

// Sets the sink for all loggers made afterwards and re-targets those made before.
void ConfigureLogging(LogTarget target, spdlog::level::level_enum level);
// Changes the level of every subsystem logger at once (SIGHUP reload).
void SetLogLevel(spdlog::level::level_enum level);
spdlog::level::level_enum CurrentLogLevel();
// The logger of one subsystem, created on first use.
std::shared_ptr<spdlog::logger> Logger(std::string_view subsystem);
// One of LogLevelNames(); nullopt for anything else.
std::optional<spdlog::level::level_enum> ParseLogLevel(std::string_view name);
// "trace", "debug", "info", "warn", "error", "critical", "off": what the config and --log-level take.
const std::vector<std::string>& LogLevelNames();
// The same, joined for messages: "trace, debug, ..., off" (or with another separator).
std::string LogLevelList(std::string_view separator = ", ");
// Flushes every subsystem logger (before exit).
void FlushLogs();
// True when stderr is connected to the journal (systemd sets JOURNAL_STREAM).
bool RunningUnderJournal();

}  // namespace robotd
