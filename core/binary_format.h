#pragma once
// The container of every stored robotd file (maps, object models, vocabulary trees, selector
// tables): an 8-byte magic naming the kind, a format version, the payload size and a CRC-32 of
// the payload. A file that is truncated, corrupt, of another kind or of another version is
// rejected with an error naming the file and the problem; nothing is loaded half.
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include "core/atomic_file.h"

namespace robotd {

uint32_t Crc32(std::string_view bytes);

// Appends little-endian (host order on x86/ARM, asserted at compile time) plain values.
class BinaryWriter {
 public:
  template <typename T>
  void Put(const T& value) {
    static_assert(std::is_trivially_copyable_v<T>);
    bytes_.append(reinterpret_cast<const char*>(&value), sizeof(T));
  }
  void PutBytes(const void* data, size_t size) { bytes_.append(static_cast<const char*>(data), size); }
  void PutString(std::string_view text) {
    Put<uint64_t>(text.size());
    bytes_.append(text);
  }
  template <typename T>
  void PutVector(const std::vector<T>& values) {
    static_assert(std::is_trivially_copyable_v<T>);
    Put<uint64_t>(values.size());
    PutBytes(values.data(), values.size() * sizeof(T));
  }
  const std::string& bytes() const { return bytes_; }

 private:
  std::string bytes_;
};

// Reads what BinaryWriter wrote; every read is bounds-checked and throws FileError on overrun.
class BinaryReader {
 public:
  BinaryReader(std::string_view bytes, std::string source) : bytes_(bytes), source_(std::move(source)) {}
  template <typename T>
  T Get() {
    static_assert(std::is_trivially_copyable_v<T>);
    T value;
    std::memcpy(&value, Take(sizeof(T)), sizeof(T));
    return value;
  }
  void GetBytes(void* out, size_t size) {
    const char* from = Take(size);
    if (size != 0) std::memcpy(out, from, size);  // `out` may be null then (an empty vector's data())
  }
  // The next `size` bytes in place (valid while the reader's bytes are): no copy.
  std::string_view GetView(size_t size) { return {Take(size), size}; }
  std::string GetString() {
    const uint64_t size = Get<uint64_t>();
    return std::string(Take(size), size);
  }
  template <typename T>
  std::vector<T> GetVector() {
    const uint64_t count = Get<uint64_t>();
    if (count > (bytes_.size() - offset_) / sizeof(T)) Fail("vector length exceeds file size");
    std::vector<T> values(count);
    GetBytes(values.data(), count * sizeof(T));
    return values;
  }
  size_t remaining() const { return bytes_.size() - offset_; }
  [[noreturn]] void Fail(const std::string& problem) const;

 private:
  const char* Take(size_t size);
  std::string_view bytes_;
  size_t offset_ = 0;
  std::string source_;
};

// Writes magic + version + size + crc + payload atomically.
void WriteContainer(const std::filesystem::path& path, std::string_view magic8, uint32_t version,
                    std::string_view payload);
// Reads and checks the container; returns the payload. `version` receives the stored version,
// which must be one of `accepted_versions`.
std::string ReadContainer(const std::filesystem::path& path, std::string_view magic8,
                          const std::vector<uint32_t>& accepted_versions, uint32_t* version = nullptr);

// The same checks as ReadContainer on a read-only memory map of the file, for stored data of
// hundreds of MB (vocabulary trees): no copy of the file is made, so loading costs about one CRC
// pass. The payload view lives as long as the object. Files are replaced by rename
// (WriteFileAtomically), so a mapping keeps seeing the version it opened.
class MappedContainer {
 public:
  MappedContainer(const std::filesystem::path& path, std::string_view magic8,
                  const std::vector<uint32_t>& accepted_versions);
  ~MappedContainer();
  MappedContainer(const MappedContainer&) = delete;
  MappedContainer& operator=(const MappedContainer&) = delete;
  std::string_view payload() const;
  uint32_t version() const { return version_; }

 private:
  const char* data_ = nullptr;
  size_t size_ = 0;
  uint32_t version_ = 0;
};

}  // namespace robotd
