#pragma once
// Splits a byte stream into newline-terminated lines with a length cap. A line over the cap is
// reported once and skipped up to its newline, so one bad client line cannot grow memory.
#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

namespace robotd {

class LineFramer {
 public:
  struct Line {
    std::string text;        // without the newline (and without a trailing '\r')
    bool too_long = false;   // text is empty; the line exceeded the cap and was dropped
  };

  explicit LineFramer(size_t max_line_bytes) : max_line_bytes_(max_line_bytes) {}
  // Feeds bytes; returns the lines they completed.
  std::vector<Line> Feed(std::string_view bytes);
  // Bytes of an unfinished line held (what a client that disconnects mid-line leaves).
  size_t pending() const { return buffer_.size(); }

 private:
  size_t max_line_bytes_;
  std::string buffer_;
  bool discarding_ = false;
};

}  // namespace robotd
