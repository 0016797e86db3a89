#pragma once
// One spdlog logger per subsystem ("daemon", "server", "ptu", ...), all sharing one sink: the
// systemd journal when the process runs under systemd, stderr otherwise.
#include <memory>
#include <optional>
#include <string_view>

#include <spdlog/spdlog.h>

namespace robotd {

enum class LogTarget { kAuto, kStderr, kJournal };

// Sets the sink for all loggers made afterwards and re-targets those made before.
void ConfigureLogging(LogTarget target, spdlog::level::level_enum level);
// Changes the level of every subsystem logger at once (SIGHUP reload).
void SetLogLevel(spdlog::level::level_enum level);
spdlog::level::level_enum CurrentLogLevel();
// The logger of one subsystem, created on first use.
std::shared_ptr<spdlog::logger> Logger(std::string_view subsystem);
// "trace", "debug", "info", "warn", "error", "critical", "off"; nullopt for anything else.
std::optional<spdlog::level::level_enum> ParseLogLevel(std::string_view name);
// Flushes every subsystem logger (before exit).
void FlushLogs();
// True when stderr is connected to the journal (systemd sets JOURNAL_STREAM).
bool RunningUnderJournal();

}  // namespace robotd
