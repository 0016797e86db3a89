#include "core/binary_format.h"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>
#include <zlib.h>

#include <bit>
#include <cerrno>

namespace robotd {

static_assert(std::endian::native == std::endian::little, "stored formats are little-endian");

namespace {

constexpr size_t kHeaderSize = 8 + 4 + 8 + 4;

}  // namespace

uint32_t Crc32(std::string_view bytes) {
  // zlib's CRC-32 (the same polynomial and result as every stored file's): a 685 MB map checks in
  // 0.12 s, our own slicing-by-8 took 0.33 s (bench_panorama --load).
  return static_cast<uint32_t>(crc32_z(0L, reinterpret_cast<const Bytef*>(bytes.data()), bytes.size()));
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

namespace {

// Checks header, version, size and CRC of a whole container file; returns the stored version.
uint32_t CheckContainer(std::string_view contents, const std::string& name, std::string_view magic8,
                        const std::vector<uint32_t>& accepted_versions) {
  if (contents.size() < kHeaderSize) throw FileError(name + ": truncated (no complete header)");
  if (contents.substr(0, 8) != magic8) {
    throw FileError(name + ": not a " + std::string(magic8) + " file (wrong magic)");
  }
  BinaryReader reader(contents.substr(8, kHeaderSize - 8), name);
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
  if (Crc32(contents.substr(kHeaderSize)) != crc)
    throw FileError(name + ": checksum mismatch (file is corrupt)");
  return stored_version;
}

}  // namespace

std::string ReadContainer(const std::filesystem::path& path, std::string_view magic8,
                          const std::vector<uint32_t>& accepted_versions, uint32_t* version) {
  std::string contents = ReadWholeFile(path);
  const uint32_t stored_version = CheckContainer(contents, path.string(), magic8, accepted_versions);
  if (version != nullptr) *version = stored_version;
  contents.erase(0, kHeaderSize);  // in place: no second buffer of the file's size
  return contents;
}

MappedContainer::MappedContainer(const std::filesystem::path& path, std::string_view magic8,
                                 const std::vector<uint32_t>& accepted_versions) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) throw FileError(path.string() + ": cannot open: " + std::strerror(errno));
  struct stat info {};
  if (::fstat(fd, &info) != 0) {
    const int saved = errno;
    ::close(fd);
    throw FileError(path.string() + ": cannot stat: " + std::strerror(saved));
  }
  size_ = static_cast<size_t>(info.st_size);
  if (size_ > 0) {
    void* mapped = ::mmap(nullptr, size_, PROT_READ, MAP_PRIVATE | MAP_POPULATE, fd, 0);
    const int saved = errno;
    ::close(fd);
    if (mapped == MAP_FAILED) throw FileError(path.string() + ": cannot map: " + std::strerror(saved));
    data_ = static_cast<const char*>(mapped);
  } else {
    ::close(fd);
  }
  try {
    version_ = CheckContainer(std::string_view(data_ == nullptr ? "" : data_, size_), path.string(), magic8,
                              accepted_versions);
  } catch (...) {
    if (data_ != nullptr) ::munmap(const_cast<char*>(data_), size_);
    throw;
  }
}

MappedContainer::~MappedContainer() {
  if (data_ != nullptr) ::munmap(const_cast<char*>(data_), size_);
}

std::string_view MappedContainer::payload() const {
  return std::string_view(data_, size_).substr(kHeaderSize);
}

}  // namespace robotd
