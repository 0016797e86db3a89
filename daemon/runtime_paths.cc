#include "daemon/runtime_paths.h"

#include <unistd.h>

#include <cstdlib>
#include <string>

namespace robotd {
namespace {

const char* NonEmptyEnv(const char* name) {
  const char* value = std::getenv(name);
  return value != nullptr && value[0] != '\0' ? value : nullptr;
}

// systemd passes colon-separated lists when a unit names several directories; ours names one.
std::filesystem::path FirstOfList(const char* value) {
  std::string text(value);
  return text.substr(0, text.find(':'));
}

}  // namespace

std::filesystem::path DefaultSocketPath() {
  if (const char* dir = NonEmptyEnv("RUNTIME_DIRECTORY")) return FirstOfList(dir) / "robotd.sock";
  if (const char* dir = NonEmptyEnv("XDG_RUNTIME_DIR")) return std::filesystem::path(dir) / "robotd" / "robotd.sock";
  if (::geteuid() == 0) return "/run/robotd/robotd.sock";
  return std::filesystem::path("/tmp") / ("robotd-" + std::to_string(::getuid())) / "robotd.sock";
}

std::filesystem::path DefaultDataDir() {
  if (const char* dir = NonEmptyEnv("STATE_DIRECTORY")) return FirstOfList(dir);
  if (const char* dir = NonEmptyEnv("XDG_STATE_HOME")) return std::filesystem::path(dir) / "robotd";
  if (::geteuid() == 0) return "/var/lib/robotd";
  if (const char* home = NonEmptyEnv("HOME")) return std::filesystem::path(home) / ".local" / "state" / "robotd";
  return std::filesystem::path("/tmp") / ("robotd-" + std::to_string(::getuid())) / "state";
}

}  // namespace robotd
