#include "daemon/line_framer.h"

namespace robotd {

std::vector<LineFramer::Line> LineFramer::Feed(std::string_view bytes) {
  std::vector<Line> lines;
  while (!bytes.empty()) {
    const size_t newline = bytes.find('\n');
    const std::string_view chunk = bytes.substr(0, newline);
    if (discarding_) {
      // Still inside an over-long line: drop until its end.
    } else if (buffer_.size() + chunk.size() > max_line_bytes_) {
      buffer_.clear();
      discarding_ = true;
      lines.push_back(Line{"", true});
    } else {
      buffer_.append(chunk);
    }
    if (newline == std::string_view::npos) break;
    if (!discarding_) {
      if (!buffer_.empty() && buffer_.back() == '\r') buffer_.pop_back();
      if (!buffer_.empty()) lines.push_back(Line{std::move(buffer_), false});
    }
    buffer_.clear();
    discarding_ = false;
    bytes.remove_prefix(newline + 1);
  }
  return lines;
}

}  // namespace robotd
