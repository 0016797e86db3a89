#pragma once
// The PTU-46 ASCII protocol, without I/O: formatting commands and parsing what the unit sends.
// Facts (Directed Perception PTU-D46 manual v2.14 and the ROS flir_ptu / MRPT / ARIA drivers):
// - A command ends with a space or CR; input is case-insensitive ("pp1000 ").
// - Success replies "*", a query "* <value>", a failure "! <message>". Terse mode (FT) gives
//   "* 0", verbose mode (FV) "* Current pan position is 0"; the value is the first number.
// - Line ends differ by firmware: CR (D46 manual), CRLF (E-series v3.3 traces), LF: accept all,
//   ignore empty lines.
// - With echo on (EE) the command text comes back before the reply: "pp * 22".
// - "!P" / "!T" arrive unsolicited, between or inside replies, when an axis hits its limit
//   (with limits enabled: the unit lost steps). The reset (R) reply is "!T!T!P!P*".
#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

namespace robotd::drivers::ptu46 {

enum class Axis { kPan, kTilt };

// One reply: ok for "*", not ok for "!"; text is what follows the mark, trimmed.
struct Reply {
  bool ok = false;
  std::string text;
  bool operator==(const Reply&) const = default;
};

// An unsolicited "!P" or "!T".
struct LimitHit {
  Axis axis = Axis::kPan;
  bool operator==(const LimitHit&) const = default;
};

using UnitEvent = std::variant<Reply, LimitHit>;

// The longest line kept: the unit's replies are well under 100 bytes; a longer run without a line
// end is noise and is dropped (limit tokens in it still count), so a babbling port cannot grow
// memory.
inline constexpr size_t kMaxLineBytes = 256;

// Splits the unit's byte stream into replies and limit tokens. Lines that are neither (banners,
// echoed commands without a reply, line noise) are dropped.
class ReplyParser {
 public:
  std::vector<UnitEvent> Feed(std::string_view bytes);
  // The reset reply may end in a bare "*" without a line end: after the line has been quiet,
  // the caller completes it with this. nullopt when the pending text is not a bare "*".
  std::optional<Reply> CompleteBareAck();
  // Forgets a partial line (before a new command, so stale bytes cannot pair with it).
  void Clear() { line_.clear(); }
  bool HasPartialLine() const { return !line_.empty(); }
  size_t PartialLineBytes() const { return line_.size(); }

 private:
  std::string line_;
};

// Parses one line without its line end: "* 0", "! Illegal argument", an echo "pp * 22".
std::optional<Reply> ParseReplyLine(std::string_view line);
// The first number in a reply text: "1234", "-907", "Current Pan position is 1234",
// "185.1428 seconds arc per position".
std::optional<double> FirstNumber(std::string_view text);
// The first number, which must be an integer.
std::optional<long> FirstInteger(std::string_view text);

// "pp" -> "pp "; ("pp", -1234) -> "pp-1234 ". Commands end with a space, as the drivers send.
std::string FormatCommand(std::string_view command);
std::string FormatCommand(std::string_view command, long value);

const char* AxisName(Axis axis);    // "pan" / "tilt"
char AxisLetter(Axis axis);         // 'p' / 't'

}  // namespace robotd::drivers::ptu46
