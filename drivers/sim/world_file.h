#pragma once
// World files (TOML, format in docs/worlds.md): textures, floor, ceiling, lighting, walls with
// doors, posters, boxes, desks and named spots, turned into the panels and slabs of a World.
#include <filesystem>
#include <string>
#include <string_view>

#include "drivers/sim/world.h"

namespace robotd::drivers::sim {

// Reads a world file; texture files are found relative to the world file's folder unless
// absolute. Throws ConfigError naming file:line:column and key for bad or unknown keys; a missing
// texture file only logs a warning and falls back to a procedural texture.
World LoadWorld(const std::filesystem::path& file);

// The same from text; `source_name` names it in errors, `base_dir` resolves relative texture paths.
World ParseWorld(std::string_view text, const std::string& source_name, const std::filesystem::path& base_dir);

}  // namespace robotd::drivers::sim
