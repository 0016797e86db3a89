#include "daemon/file_access.h"

#include <cstdlib>
#include <opencv2/imgcodecs.hpp>

#include "core/options_check.h"
#include "daemon/protocol.h"

namespace robotd {
namespace {

using protocol::CommandError;

// `path` is `dir` or lies below it (both absolute and lexically normal).
bool Inside(const std::filesystem::path& path, const std::filesystem::path& dir) {
  auto p = path.begin();
  for (auto d = dir.begin(); d != dir.end(); ++d, ++p) {
    if (d->empty()) continue;  // the empty element a trailing slash leaves
    if (p == path.end() || *p != *d) return false;
  }
  return true;
}

std::filesystem::path Resolved(const std::filesystem::path& path) {
  std::error_code ec;
  std::filesystem::path resolved = std::filesystem::weakly_canonical(path, ec);
  if (ec) resolved = path.lexically_normal();
  return resolved;
}

}  // namespace

void FileAccessOptions::Check() const {
  OptionsCheck check("FileAccessOptions");
  check.NotEmpty("data_dir", data_dir.native())
      .InRange("max_image_bytes", static_cast<double>(max_image_bytes), 1024, 4.0 * (1ull << 30));
  for (const std::filesystem::path& dir : dirs) {
    check.That(dir.is_absolute(), "dirs", "\"" + dir.string() + "\" is not an absolute path");
  }
}

FileAccess::FileAccess(FileAccessOptions options) : options_(std::move(options)) { options_.Check(); }

std::filesystem::path FileAccess::Resolve(const std::string& requested) const {
  if (requested.empty()) throw CommandError(protocol::kInvalidArgs, "the path is empty");
  std::filesystem::path path(requested);
  if (path.is_relative()) path = std::filesystem::absolute(options_.data_dir) / path;
  const std::filesystem::path resolved = Resolved(path);
  const std::filesystem::path data_dir = Resolved(std::filesystem::absolute(options_.data_dir));
  if (Inside(resolved, data_dir)) return resolved;
  for (const std::filesystem::path& dir : options_.dirs) {
    if (Inside(resolved, Resolved(dir))) return resolved;
  }
  std::string allowed = data_dir.string();
  for (const std::filesystem::path& dir : options_.dirs) allowed += ", " + dir.string();
  throw CommandError(protocol::kNotAllowed, requested + " is outside the folders commands may use (" +
                                                allowed + "; add one to daemon.file_dirs)");
}

cv::Mat FileAccess::ReadImage(const std::string& requested) const {
  const std::filesystem::path path = Resolve(requested);
  std::error_code ec;
  const uintmax_t bytes = std::filesystem::file_size(path, ec);
  if (ec)
    throw CommandError(protocol::kNotFound,
                       "cannot read an image from " + path.string() + ": " + ec.message());
  if (bytes > options_.max_image_bytes) {
    throw CommandError(protocol::kInvalidArgs, path.string() + " has " + std::to_string(bytes) +
                                                   " bytes, over daemon.max_image_bytes = " +
                                                   std::to_string(options_.max_image_bytes));
  }
  cv::Mat image;
  try {
    image = cv::imread(path.string(), cv::IMREAD_COLOR);
  } catch (const cv::Exception& error) {
    // OpenCV throws when the header declares more than CV_IO_MAX_IMAGE_PIXELS.
    throw CommandError(protocol::kInvalidArgs, "cannot decode " + path.string() + ": " + error.what());
  }
  if (image.empty()) throw CommandError(protocol::kNotFound, "cannot read an image from " + path.string());
  if (static_cast<uint64_t>(image.total()) > kMaxImagePixels) {
    throw CommandError(protocol::kInvalidArgs, path.string() + " has " + std::to_string(image.total()) +
                                                   " pixels, over " + std::to_string(kMaxImagePixels));
  }
  return image;
}

void LimitDecodedImagePixels() {
  ::setenv("CV_IO_MAX_IMAGE_PIXELS", std::to_string(kMaxImagePixels).c_str(), /*overwrite=*/0);
}

}  // namespace robotd
