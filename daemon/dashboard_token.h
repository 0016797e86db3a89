#pragma once
// The secret that the dashboard's moving commands (`goto`, `cancel`) need: given in the
// configuration, or kept in a file of the data directory (created with a random token, mode 0600,
// when missing). Compared in constant time, so the time a refusal takes says nothing about how
// much of a guess was right.
#include <filesystem>
#include <string>
#include <string_view>

namespace robotd {

// True when `given` equals `expected`; the time taken depends only on the lengths. An empty
// `expected` matches nothing.
bool TokenMatches(std::string_view expected, std::string_view given);

// The token in `path` (surrounding whitespace removed). A missing file is created with 32 random
// bytes in hex (from /dev/urandom), written to a temporary file of mode 0600, synced and renamed.
// Throws FileError naming the path when it cannot be read or written, or when it holds no token.
std::string LoadOrCreateToken(const std::filesystem::path& path);

}  // namespace robotd
