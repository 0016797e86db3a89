#pragma once
// Which files a client may name in a command: `recognize path=...` reads an image, `map.render
// path=...` writes one. A socket client runs as another user than the daemon, so a path is
// resolved (relative to the data directory, `..` and symlinks followed) and must lie inside the
// data directory or one of `[daemon] file_dirs`; an image over the size limits is refused before
// it is decoded whole (docs/security.md).
#include <cstdint>
#include <filesystem>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace robotd {

// Decoders refuse images with more pixels than this (OpenCV's CV_IO_MAX_IMAGE_PIXELS, which
// main() sets before anything is decoded; ~8000 x 8000).
inline constexpr uint64_t kMaxImagePixels = 64ull << 20;

struct FileAccessOptions {
  std::filesystem::path data_dir;           // always allowed
  std::vector<std::filesystem::path> dirs;  // [daemon] file_dirs: absolute folders
  uint64_t max_image_bytes = 64ull << 20;   // [daemon] max_image_bytes: an image file's size

  // Throws std::invalid_argument naming the field (core/options_check.h).
  void Check() const;
};

class FileAccess {
 public:
  explicit FileAccess(FileAccessOptions options);

  // The file `requested` names, absolute and resolved; protocol::CommandError `not_allowed`
  // when it lies outside every allowed folder, `invalid_args` when it is empty.
  std::filesystem::path Resolve(const std::string& requested) const;
  // Resolve(), then decode it as a colour image: `not_found` when it cannot be read or is no
  // image, `invalid_args` when the file or the picture is over the limits.
  cv::Mat ReadImage(const std::string& requested) const;

  const FileAccessOptions& options() const { return options_; }

 private:
  FileAccessOptions options_;
};

// Sets OpenCV's decoder limit (CV_IO_MAX_IMAGE_PIXELS) to kMaxImagePixels unless the
// environment already sets it. Call before any thread starts and before anything is decoded.
void LimitDecodedImagePixels();

}  // namespace robotd
