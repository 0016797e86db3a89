#include "drivers/ptu46/internal/ptu46_link.h"

#include <chrono>
#include <cstdio>

namespace robotd::drivers::ptu46::internal {
namespace {

using Steady = std::chrono::steady_clock;

// After this much silence a pending bare "*" (the reset reply "!T!T!P!P*" may lack a line end)
// counts as a complete reply.
constexpr Seconds kBareAckQuiet{0.1};
constexpr Seconds kReadSlice{0.05};

std::string Trimmed(const std::string& command) {
  const size_t end = command.find_last_not_of(' ');
  return end == std::string::npos ? command : command.substr(0, end + 1);
}

}  // namespace

Ptu46Link::Ptu46Link(std::unique_ptr<SerialPort> port, std::function<void(Axis)> on_limit_hit,
                     const std::atomic<bool>* interrupt)
    : port_(std::move(port)), on_limit_hit_(std::move(on_limit_hit)), interrupt_(interrupt) {}

void Ptu46Link::Dispatch(const std::vector<UnitEvent>& events, std::optional<Reply>* reply,
                         bool report_limit_hits) {
  for (const UnitEvent& event : events) {
    if (const auto* hit = std::get_if<LimitHit>(&event)) {
      if (report_limit_hits) on_limit_hit_(hit->axis);
    } else if (reply != nullptr && !reply->has_value()) {
      *reply = std::get<Reply>(event);
    }
  }
}

void Ptu46Link::DrainStaleInput() {
  // Replies nobody waits for any more (a late answer to a timed-out command) must not pair with
  // the next command; limit tokens among them still count. Drivers flush before each command too
  // (flir_ptu, docs/hardware.md, PTU-46).
  uint8_t buffer[256];
  while (size_t n = port_->Read(buffer, Seconds(0))) {
    Dispatch(parser_.Feed(std::string_view(reinterpret_cast<const char*>(buffer), n)), nullptr, true);
  }
  parser_.Clear();
}

std::string Ptu46Link::Command(const std::string& command, Seconds timeout, bool limit_tokens_expected) {
  DrainStaleInput();
  port_->Write(command, timeout);
  const auto start = Steady::now();
  const auto deadline = start + std::chrono::duration_cast<Steady::duration>(timeout);
  auto last_byte = start;
  uint8_t buffer[256];
  while (true) {
    if (interrupt_ != nullptr && interrupt_->load()) {
      throw DriverError("ptu46", "'" + Trimmed(command) + "' interrupted: the driver is closing");
    }
    const auto now = Steady::now();
    const Seconds left = std::chrono::duration_cast<Seconds>(deadline - now);
    const size_t n = port_->Read(buffer, std::clamp(left, Seconds(0), kReadSlice));
    std::optional<Reply> reply;
    if (n > 0) {
      last_byte = Steady::now();
      Dispatch(parser_.Feed(std::string_view(reinterpret_cast<const char*>(buffer), n)), &reply,
               !limit_tokens_expected);
    } else if (parser_.HasPartialLine() && Steady::now() - last_byte >= kBareAckQuiet) {
      reply = parser_.CompleteBareAck();
    }
    if (reply) {
      if (!reply->ok) throw Ptu46Error(Trimmed(command), reply->text);
      return reply->text;
    }
    if (Steady::now() >= deadline) {
      char seconds[32];
      std::snprintf(seconds, sizeof seconds, "%.2f", timeout.count());
      throw Ptu46LinkError("no reply to '" + Trimmed(command) + "' within " + seconds + " s on " +
                           port_->Path());
    }
  }
}

}  // namespace robotd::drivers::ptu46::internal
