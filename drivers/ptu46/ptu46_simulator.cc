#include "drivers/ptu46/ptu46_simulator.h"

#include "core/locked_copy.h"
#include "core/options_check.h"

namespace robotd::drivers::ptu46 {
namespace {
constexpr Seconds kPollInterval{0.002};  // between two looks at the pty: bounds the reply latency
constexpr const char* kResetTokens[] = {"!T", "!T", "!P", "!P"};  // tilt both limits, then pan
}  // namespace

void Ptu46SimulatorOptions::Check() const {
  unit.Check();
  OptionsCheck("Ptu46SimulatorOptions")
      .That(line_end == "\r" || line_end == "\r\n" || line_end == "\n", "line_end",
            "must be \"\\r\", \"\\r\\n\" or \"\\n\"");
}

Ptu46Simulator::Ptu46Simulator(Ptu46SimulatorOptions options, std::shared_ptr<Clock> clock)
    : options_(std::move(options)),
      clock_(std::move(clock)),
      pty_(options_.link_path),
      unit_(options_.unit),
      random_(options_.seed) {
  options_.Check();
  loop_.Start([this] { Serve(); });
}

Ptu46Simulator::~Ptu46Simulator() { loop_.Stop(); }

std::string Ptu46Simulator::Path() const {
  return UnderLock(mutex_, [&] { return pty_.Path(); });
}

void Ptu46Simulator::InjectGarbage(size_t bytes) {
  std::lock_guard lock(mutex_);
  garbage_bytes_ += bytes;
}

void Ptu46Simulator::DropReplies(int count) {
  std::lock_guard lock(mutex_);
  drop_replies_ += count;
}

void Ptu46Simulator::SetSilent(bool silent) {
  std::lock_guard lock(mutex_);
  silent_ = silent;
}

void Ptu46Simulator::Unplug() {
  std::lock_guard lock(mutex_);
  pty_.Hangup();
  input_.clear();
  waiting_ = Waiting::kNothing;
}

void Ptu46Simulator::Plug() {
  std::lock_guard lock(mutex_);
  if (!pty_.IsOpen()) pty_.Reopen();
}

void Ptu46Simulator::EmitLimitHit(Axis axis) {
  std::lock_guard lock(mutex_);
  Emit(axis == Axis::kPan ? "!P" : "!T");
}

void Ptu46Simulator::Jam(Axis axis, bool jammed) {
  std::lock_guard lock(mutex_);
  unit_.SetJammed(axis, jammed, clock_->Now());
}

void Ptu46Simulator::RefuseNext(std::string message) {
  std::lock_guard lock(mutex_);
  refusal_ = std::move(message);
}

std::vector<std::string> Ptu46Simulator::ReceivedCommands() const { return LockedCopy(mutex_, received_); }

long Ptu46Simulator::Position(Axis axis) {
  std::lock_guard lock(mutex_);
  return unit_.Position(axis, clock_->Now());
}

void Ptu46Simulator::Emit(const std::string& bytes) {
  if (!silent_) pty_.Write(bytes);
}

void Ptu46Simulator::SendReply(const std::string& echo, const std::string& reply) {
  if (drop_replies_ > 0) {
    --drop_replies_;
    return;
  }
  if (garbage_bytes_ > 0) {
    // Line noise: any byte but the line ends and the reply marks, then a line end.
    std::string noise;
    std::uniform_int_distribution<int> byte(0, 255);
    while (noise.size() < garbage_bytes_) {
      const char c = static_cast<char>(byte(random_));
      if (c != '\r' && c != '\n' && c != '*' && c != '!') noise.push_back(c);
    }
    garbage_bytes_ = 0;
    Emit(noise + options_.line_end);
  }
  Emit(echo + reply + options_.line_end);
}

void Ptu46Simulator::ProcessInput(Seconds now) {
  while (waiting_ == Waiting::kNothing) {
    const size_t end = input_.find_first_of(" \r\n");
    if (end == std::string::npos) return;
    const std::string token = input_.substr(0, end);
    input_.erase(0, end + 1);
    if (token.empty()) continue;
    received_.push_back(token);
    // With echo on, the unit sends the command text back before its reply (manual p.19).
    const std::string echo = unit_.echo() ? token + " " : "";
    if (!refusal_.empty()) {
      SendReply(echo, "! " + refusal_);
      refusal_.clear();
      continue;
    }
    const Ptu46UnitModel::Response response = unit_.Execute(token, now);
    switch (response.completion) {
      case Ptu46UnitModel::Completion::kNow:
        SendReply(echo, response.reply);
        break;
      case Ptu46UnitModel::Completion::kAfterMotion:
        waiting_ = Waiting::kMotion;
        waiting_echo_ = echo;
        break;
      case Ptu46UnitModel::Completion::kAfterReset:
        waiting_ = Waiting::kReset;
        waiting_echo_ = echo;
        reset_start_ = now;
        reset_tokens_sent_ = 0;
        Emit(echo);
        waiting_echo_.clear();
        break;
    }
  }
}

void Ptu46Simulator::Serve() {
  uint8_t buffer[256];
  // Never wait while holding the lock: fault injection and observation from other threads
  // must get it promptly (std::mutex is not fair).
  std::this_thread::sleep_for(kPollInterval);
  std::unique_lock lock(mutex_);
  if (!pty_.IsOpen()) return;
  const size_t n = pty_.Read(buffer, Seconds(0));
  input_.append(reinterpret_cast<const char*>(buffer), n);
  const Seconds now = clock_->Now();
  if (waiting_ == Waiting::kMotion && !unit_.Moving(now)) {
    waiting_ = Waiting::kNothing;
    SendReply(waiting_echo_, "*");
  }
  if (waiting_ == Waiting::kReset) {
    const Seconds step = options_.unit.reset_duration / 5.0;
    while (reset_tokens_sent_ < 4 && now - reset_start_ >= step * (reset_tokens_sent_ + 1.0)) {
      Emit(kResetTokens[reset_tokens_sent_++]);
    }
    if (now - reset_start_ >= options_.unit.reset_duration) {
      unit_.FinishReset(now);
      waiting_ = Waiting::kNothing;
      SendReply("", "*");  // "!T!T!P!P*" followed by the line end
    }
  }
  ProcessInput(now);
}

}  // namespace robotd::drivers::ptu46
