#include "daemon/dashboard_token.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>

#include "core/atomic_file.h"

namespace robotd {
namespace dashboard_token_cc {

std::string Trimmed(const std::string& text) {
  const size_t begin = text.find_first_not_of(" \t\r\n");
  if (begin == std::string::npos) return "";
  const size_t end = text.find_last_not_of(" \t\r\n");
  return text.substr(begin, end - begin + 1);
}

std::string RandomHex(size_t bytes) {
  std::ifstream random("/dev/urandom", std::ios::binary);
  std::string raw(bytes, '\0');
  if (!random.read(raw.data(), static_cast<std::streamsize>(bytes)))
    throw FileError("cannot read /dev/urandom");
  static constexpr char kDigits[] = "0123456789abcdef";
  std::string hex;
  for (unsigned char byte : raw) {
    hex += kDigits[byte >> 4];
    hex += kDigits[byte & 15];
  }
  return hex;
}

void WritePrivateFile(const std::filesystem::path& path, const std::string& contents) {
  const std::filesystem::path temporary = path.string() + ".tmp";
  const auto fail = [&](const std::string& what) {
    const std::string error = std::strerror(errno);
    ::unlink(temporary.c_str());
    throw FileError("cannot " + what + " " + path.string() + ": " + error);
  };
  const int fd = ::open(temporary.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0600);
  if (fd < 0) fail("create");
  const bool written =
      ::write(fd, contents.data(), contents.size()) == static_cast<ssize_t>(contents.size()) &&
      ::fsync(fd) == 0;
  ::close(fd);
  if (!written) fail("write");
  if (::rename(temporary.c_str(), path.c_str()) != 0) fail("rename a temporary file to");
}

}  // namespace dashboard_token_cc

bool TokenMatches(std::string_view expected, std::string_view given) {
  if (expected.empty()) return false;
  // Every byte of `given` is looked at whatever the outcome; the lengths may leak, the contents not.
  unsigned char difference = expected.size() == given.size() ? 0 : 1;
  for (size_t i = 0; i < given.size(); ++i) {
    difference |= static_cast<unsigned char>(given[i] ^ expected[i % expected.size()]);
  }
  return difference == 0;
}

std::string LoadOrCreateToken(const std::filesystem::path& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) {
    if (path.has_parent_path()) std::filesystem::create_directories(path.parent_path(), ec);
    dashboard_token_cc::WritePrivateFile(path, dashboard_token_cc::RandomHex(32) + "\n");
  }
  const std::string token = dashboard_token_cc::Trimmed(ReadWholeFile(path));
  if (token.empty()) throw FileError(path.string() + " holds no token");
  return token;
}

}  // namespace robotd
