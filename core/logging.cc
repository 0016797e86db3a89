#include "core/logging.h"

#include <sys/stat.h>

#include <cstdio>
#include <cstdlib>
#include <mutex>
#include <string>
#include <vector>

#include <spdlog/sinks/stdout_sinks.h>
#include <spdlog/sinks/systemd_sink.h>

namespace robotd {
namespace {

struct LoggingState {
  std::mutex mutex;
  spdlog::sink_ptr sink;
  spdlog::level::level_enum level = spdlog::level::info;
  std::vector<std::shared_ptr<spdlog::logger>> loggers;
};

LoggingState& State() {
  static LoggingState state;
  return state;
}

spdlog::sink_ptr MakeSink(LogTarget target) {
  if (target == LogTarget::kAuto) target = RunningUnderJournal() ? LogTarget::kJournal : LogTarget::kStderr;
  spdlog::sink_ptr sink;
  if (target == LogTarget::kJournal) {
    // The journal records time, pid and unit itself.
    sink = std::make_shared<spdlog::sinks::systemd_sink_mt>("robotd");
    sink->set_pattern("[%n] %v");
  } else {
    sink = std::make_shared<spdlog::sinks::stderr_sink_mt>();
    sink->set_pattern("%Y-%m-%d %H:%M:%S.%e %^%-5l%$ [%n] %v");
  }
  return sink;
}

}  // namespace

bool RunningUnderJournal() {
  // JOURNAL_STREAM is "device:inode" of the journal stream; it holds only if stderr is that stream.
  const char* stream = std::getenv("JOURNAL_STREAM");
  if (stream == nullptr) return false;
  struct stat st {};
  if (fstat(fileno(stderr), &st) != 0) return false;
  const std::string expected = std::to_string(st.st_dev) + ":" + std::to_string(st.st_ino);
  return expected == stream;
}

void ConfigureLogging(LogTarget target, spdlog::level::level_enum level) {
  LoggingState& state = State();
  std::lock_guard lock(state.mutex);
  state.sink = MakeSink(target);
  state.level = level;
  for (auto& logger : state.loggers) {
    logger->sinks() = {state.sink};
    logger->set_level(level);
  }
}

void SetLogLevel(spdlog::level::level_enum level) {
  LoggingState& state = State();
  std::lock_guard lock(state.mutex);
  state.level = level;
  for (auto& logger : state.loggers) logger->set_level(level);
}

spdlog::level::level_enum CurrentLogLevel() {
  LoggingState& state = State();
  std::lock_guard lock(state.mutex);
  return state.level;
}

void FlushLogs() {
  LoggingState& state = State();
  std::lock_guard lock(state.mutex);
  for (auto& logger : state.loggers) logger->flush();
}

std::shared_ptr<spdlog::logger> Logger(std::string_view subsystem) {
  LoggingState& state = State();
  std::lock_guard lock(state.mutex);
  for (auto& logger : state.loggers) {
    if (logger->name() == subsystem) return logger;
  }
  if (!state.sink) state.sink = MakeSink(LogTarget::kAuto);
  auto logger = std::make_shared<spdlog::logger>(std::string(subsystem), state.sink);
  logger->set_level(state.level);
  logger->flush_on(spdlog::level::warn);
  state.loggers.push_back(logger);
  return logger;
}

namespace logging {

// The level names, the one list of them.
constexpr std::pair<std::string_view, spdlog::level::level_enum> kLevels[] = {
    {"trace", spdlog::level::trace}, {"debug", spdlog::level::debug}, {"info", spdlog::level::info},
    {"warn", spdlog::level::warn},   {"error", spdlog::level::err},   {"critical", spdlog::level::critical},
    {"off", spdlog::level::off}};

}  // namespace logging

std::optional<spdlog::level::level_enum> ParseLogLevel(std::string_view name) {
  for (const auto& [text, level] : logging::kLevels) {
    if (text == name) return level;
  }
  return std::nullopt;
}

const std::vector<std::string>& LogLevelNames() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> list;
    for (const auto& [text, level] : logging::kLevels) list.emplace_back(text);
    return list;
  }();
  return names;
}

std::string LogLevelList(std::string_view separator) {
  std::string list;
  for (const std::string& name : LogLevelNames()) list += (list.empty() ? "" : std::string(separator)) + name;
  return list;
}

}  // namespace robotd
