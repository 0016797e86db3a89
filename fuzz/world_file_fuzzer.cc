// World files (drivers/sim/world_file.h ParseWorld, format in docs/worlds.md): any text is a world
// or a ConfigError naming the place; nothing else escapes. Texture paths resolve against an
// empty scratch folder (a missing texture falls back to a procedural one).
#include <string_view>

#include "core/config_reader.h"
#include "drivers/sim/world_file.h"
#include "fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  robotd::fuzz::QuietLogs();
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  try {
    (void)robotd::drivers::sim::ParseWorld(text, "fuzz.toml", robotd::fuzz::ScratchDir());
  } catch (const robotd::ConfigError&) {
  }
  return 0;
}
