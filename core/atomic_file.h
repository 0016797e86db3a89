#pragma once
// Stored data is never left half-written: write to a temporary file beside the target, fsync it,
// rename it over the target, fsync the directory.
#include <filesystem>
#include <stdexcept>
#include <string>
#include <string_view>

namespace robotd {

class FileError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Replaces `path` with `contents` atomically; throws FileError naming the path and errno text.
void WriteFileAtomically(const std::filesystem::path& path, std::string_view contents);
// Reads a whole file; throws FileError when it cannot.
std::string ReadWholeFile(const std::filesystem::path& path);

}  // namespace robotd
