// The configuration loader (daemon/daemon_config.h CheckConfig: TOML syntax, every section's keys,
// types and ranges, the driver sections): any file is accepted or refused with a ConfigError (or
// a FileError for a file it names that cannot be read); nothing else escapes.
#include <string_view>

#include "core/atomic_file.h"
#include "core/config_reader.h"
#include "daemon/daemon_config.h"
#include "fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  robotd::fuzz::QuietLogs();
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  const std::filesystem::path path = robotd::fuzz::ScratchFile("robotd.toml", text);
  try {
    (void)robotd::CheckConfig(path, robotd::ConfigOverrides{});
  } catch (const robotd::ConfigError&) {
  } catch (const robotd::FileError&) {
  }
  return 0;
}
