#include "drivers/ptu46/ptu46_protocol.h"

#include <cctype>
#include <charconv>
#include <cmath>

namespace robotd::drivers::ptu46 {
namespace {

std::string_view Trim(std::string_view text) {
  while (!text.empty() && std::isspace(static_cast<unsigned char>(text.front()))) text.remove_prefix(1);
  while (!text.empty() && std::isspace(static_cast<unsigned char>(text.back()))) text.remove_suffix(1);
  return text;
}

Reply MakeReply(std::string_view from_mark) {
  return Reply{from_mark.front() == '*', std::string(Trim(from_mark.substr(1)))};
}

}  // namespace

std::optional<Reply> ParseReplyLine(std::string_view line) {
  line = Trim(line);
  if (line.empty()) return std::nullopt;
  if (line.front() == '*' || line.front() == '!') return MakeReply(line);
  // An echoed command before its reply: "pp * 22", "pp5000 ! Maximum allowable ...". The mark
  // follows a space and is followed by a space or the line end.
  for (size_t i = 1; i < line.size(); ++i) {
    const char c = line[i];
    if ((c == '*' || c == '!') && line[i - 1] == ' ' && (i + 1 == line.size() || line[i + 1] == ' ')) {
      return MakeReply(line.substr(i));
    }
  }
  return std::nullopt;
}

std::vector<UnitEvent> ReplyParser::Feed(std::string_view bytes) {
  std::vector<UnitEvent> events;
  for (const char c : bytes) {
    if (c == '\r' || c == '\n') {
      if (auto reply = ParseReplyLine(line_)) events.emplace_back(*reply);
      line_.clear();
      continue;
    }
    if (line_.size() == kMaxLineBytes) line_.clear();  // noise: no reply is this long
    line_.push_back(c);
    // "!P" / "!T" are tokens of their own wherever they appear (error texts start "! ").
    const size_t n = line_.size();
    if (n >= 2 && line_[n - 2] == '!' && (line_[n - 1] == 'P' || line_[n - 1] == 'T')) {
      events.emplace_back(LimitHit{line_[n - 1] == 'P' ? Axis::kPan : Axis::kTilt});
      line_.resize(n - 2);
    }
  }
  return events;
}

std::optional<Reply> ReplyParser::CompleteBareAck() {
  if (Trim(line_) != "*") return std::nullopt;
  line_.clear();
  return Reply{true, ""};
}

std::optional<double> FirstNumber(std::string_view text) {
  for (size_t i = 0; i < text.size(); ++i) {
    const bool sign = (text[i] == '-' || text[i] == '+') && i + 1 < text.size() &&
                      std::isdigit(static_cast<unsigned char>(text[i + 1]));
    if (!sign && !std::isdigit(static_cast<unsigned char>(text[i]))) continue;
    size_t end = i + 1;
    while (end < text.size() && (std::isdigit(static_cast<unsigned char>(text[end])) || text[end] == '.')) ++end;
    std::string_view number = text.substr(i, end - i);
    if (number.front() == '+') number.remove_prefix(1);
    double value = 0;
    const auto result = std::from_chars(number.data(), number.data() + number.size(), value);
    if (result.ec != std::errc()) return std::nullopt;
    return value;
  }
  return std::nullopt;
}

std::optional<long> FirstInteger(std::string_view text) {
  const auto value = FirstNumber(text);
  // Also refuses what does not fit a long (converting it would be undefined).
  if (!value || std::floor(*value) != *value || !(std::fabs(*value) < 9.2e18)) return std::nullopt;
  return static_cast<long>(*value);
}

std::string FormatCommand(std::string_view command) { return std::string(command) + " "; }

std::string FormatCommand(std::string_view command, long value) {
  return std::string(command) + std::to_string(value) + " ";
}

const char* AxisName(Axis axis) { return axis == Axis::kPan ? "pan" : "tilt"; }
char AxisLetter(Axis axis) { return axis == Axis::kPan ? 'p' : 't'; }

}  // namespace robotd::drivers::ptu46
