#pragma once
// What the fuzzers share: quiet logs, a scratch file per process for the parsers that read
// files, and the robotd container (core/binary_format.h) around a fuzzed payload, so that the
// fuzzer explores the payload's parser instead of failing the CRC on almost every input.
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "core/binary_format.h"
#include "core/logging.h"

namespace robotd::fuzz {

inline void QuietLogs() {
  static const bool done = [] {
    SetLogLevel(spdlog::level::off);
    return true;
  }();
  (void)done;
}

// A folder of this process (in /dev/shm when there is one: no disk writes per input), removed
// when the fuzzer exits.
inline const std::filesystem::path& ScratchDir() {
  struct Folder {
    Folder() {
      const std::filesystem::path base = std::filesystem::is_directory("/dev/shm") ? std::filesystem::path("/dev/shm")
                                                                                 : std::filesystem::temp_directory_path();
      path = base / ("robotd-fuzz-" + std::to_string(::getpid()));
      std::filesystem::create_directories(path);
    }
    ~Folder() {
      std::error_code error;
      std::filesystem::remove_all(path, error);
    }
    std::filesystem::path path;
  };
  static const Folder folder;
  return folder.path;
}

// Writes `bytes` to ScratchDir()/name (plainly: the fuzzed parser is the reader, not the writer).
inline std::filesystem::path ScratchFile(const std::string& name, std::string_view bytes) {
  const std::filesystem::path path = ScratchDir() / name;
  std::FILE* file = std::fopen(path.c_str(), "wb");
  if (file == nullptr) std::abort();
  if (!bytes.empty() && std::fwrite(bytes.data(), 1, bytes.size(), file) != bytes.size()) std::abort();
  std::fclose(file);
  return path;
}

// A container file of `magic8` and `version` around `payload`; `break_crc` stores a wrong CRC.
inline std::string Container(std::string_view magic8, uint32_t version, std::string_view payload,
                             bool break_crc = false) {
  BinaryWriter header;
  header.PutBytes(magic8.data(), 8);
  header.Put<uint32_t>(version);
  header.Put<uint64_t>(payload.size());
  header.Put<uint32_t>(Crc32(payload) ^ (break_crc ? 1u : 0u));
  std::string bytes = header.bytes();
  bytes.append(payload);
  return bytes;
}

// Inputs of the container fuzzers: byte 0 picks the stored version (index into `versions`, and
// bit 7 a broken CRC), the rest is the payload. The corpus files are made the same way
// (fuzz/make_corpus).
struct ContainerInput {
  uint32_t version;
  bool break_crc;
  std::string_view payload;
};
inline ContainerInput SplitContainerInput(const uint8_t* data, size_t size, const std::vector<uint32_t>& versions) {
  if (size == 0) return {versions.back(), false, {}};
  return {versions[(data[0] & 0x7f) % versions.size()], (data[0] & 0x80) != 0,
          std::string_view(reinterpret_cast<const char*>(data) + 1, size - 1)};
}

}  // namespace robotd::fuzz
