#include "core/binary_format.h"

#include <array>
#include <bit>

namespace robotd {

static_assert(std::endian::native == std::endian::little, "stored formats are little-endian");

namespace {

constexpr size_t kHeaderSize = 8 + 4 + 8 + 4;

std::array<uint32_t, 256> MakeCrcTable() {
  std::array<uint32_t, 256> table{};
  for (uint32_t i = 0; i < 256; ++i) {
    uint32_t c = i;
    for (int k = 0; k < 8; ++k) c = (c & 1) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
    table[i] = c;
  }
  return table;
}

}  // namespace

uint32_t Crc32(std::string_view bytes) {
  static const std::array<uint32_t, 256> table = MakeCrcTable();
  uint32_t crc = 0xFFFFFFFFu;
  for (unsigned char byte : bytes) crc = table[(crc ^ byte) & 0xFF] ^ (crc >> 8);
  return crc ^ 0xFFFFFFFFu;
}

void BinaryReader::Fail(const std::string& problem) const {
  throw FileError(source_ + ": " + problem + " (at byte " + std::to_string(offset_) + ")");
}

const char* BinaryReader::Take(size_t size) {
  if (size > bytes_.size() - offset_) Fail("unexpected end of data");
  const char* at = bytes_.data() + offset_;
  offset_ += size;
  return at;
}

void WriteContainer(const std::filesystem::path& path, std::string_view magic8, uint32_t version,
                    std::string_view payload) {
  if (magic8.size() != 8) throw std::invalid_argument("container magic must be 8 bytes");
  BinaryWriter header;
  header.PutBytes(magic8.data(), 8);
  header.Put<uint32_t>(version);
  header.Put<uint64_t>(payload.size());
  header.Put<uint32_t>(Crc32(payload));
  std::string contents = header.bytes();
  contents.append(payload);
  WriteFileAtomically(path, contents);
}

std::string ReadContainer(const std::filesystem::path& path, std::string_view magic8,
                          const std::vector<uint32_t>& accepted_versions, uint32_t* version) {
  std::string contents = ReadWholeFile(path);
  const std::string name = path.string();
  if (contents.size() < kHeaderSize) throw FileError(name + ": truncated (no complete header)");
  if (std::string_view(contents).substr(0, 8) != magic8) {
    throw FileError(name + ": not a " + std::string(magic8) + " file (wrong magic)");
  }
  BinaryReader reader(std::string_view(contents).substr(8, kHeaderSize - 8), name);
  const uint32_t stored_version = reader.Get<uint32_t>();
  const uint64_t size = reader.Get<uint64_t>();
  const uint32_t crc = reader.Get<uint32_t>();
  bool accepted = false;
  for (uint32_t v : accepted_versions) accepted = accepted || v == stored_version;
  if (!accepted) throw FileError(name + ": unsupported format version " + std::to_string(stored_version));
  if (contents.size() - kHeaderSize != size) {
    throw FileError(name + ": truncated or padded (payload " + std::to_string(contents.size() - kHeaderSize) +
                    " bytes, header says " + std::to_string(size) + ")");
  }
  std::string payload = contents.substr(kHeaderSize);
  if (Crc32(payload) != crc) throw FileError(name + ": checksum mismatch (file is corrupt)");
  if (version != nullptr) *version = stored_version;
  return payload;
}

}  // namespace robotd
