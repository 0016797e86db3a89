#pragma once
// A PTU-46 on the far side of a pseudo-terminal: a thread reads the command bytes a driver
// writes to the pty, runs them through Ptu46UnitModel and writes the replies back, byte for
// byte as a unit would (echo, terse/verbose, the chosen line end, the delayed replies of "A" and
// "R", unsolicited "!P"/"!T"). Faults are injected from any thread. Used by the driver's tests
// and by the robotd-device-sim tool.
#include <atomic>
#include <cstdint>
#include <memory>
#include <mutex>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "core/clock.h"
#include "core/loop_thread.h"
#include "drivers/ptu46/ptu46_unit_model.h"
#include "drivers/serial/pseudo_terminal.h"

namespace robotd::drivers::ptu46 {

struct Ptu46SimulatorOptions {
  Ptu46UnitOptions unit;
  std::string link_path;          // stable path of the pty (a symlink); "" = the /dev/pts/N name
  std::string line_end = "\r\n";  // "\r" (D46 manual), "\r\n" (E-series traces) or "\n"
  uint32_t seed = 1;              // for the garbage bytes
  // Throws std::invalid_argument naming the field (core/options_check.h).
  void Check() const;
};

class Ptu46Simulator {
 public:
  Ptu46Simulator(Ptu46SimulatorOptions options, std::shared_ptr<Clock> clock);
  ~Ptu46Simulator();
  Ptu46Simulator(const Ptu46Simulator&) = delete;
  Ptu46Simulator& operator=(const Ptu46Simulator&) = delete;

  // The path a driver opens.
  std::string Path() const;

  // Faults.
  void InjectGarbage(size_t bytes);  // a burst of line noise (its own line) before the next reply
  void DropReplies(int count);       // the next `count` replies are never sent
  void SetSilent(bool silent);       // reads and executes commands but answers nothing
  void Unplug();                     // the pty goes away: the driver's port hangs up
  void Plug();                       // a new pty appears under the same link path
  void EmitLimitHit(Axis axis);      // an unsolicited "!P" / "!T" now
  void RefuseNext(std::string message);
  void Jam(Axis axis, bool jammed);  // the axis stops moving (a stalled motor) until freed  // the next command is answered "! <message>" (e.g. "Axis Error")

  // Observation, for tests.
  std::vector<std::string> ReceivedCommands() const;  // every command token, as received
  long Position(Axis axis);

 private:
  void Serve();
  void ProcessInput(Seconds now);
  void SendReply(const std::string& echo, const std::string& reply);
  void Emit(const std::string& bytes);

  Ptu46SimulatorOptions options_;
  std::shared_ptr<Clock> clock_;
  mutable std::mutex mutex_;
  PseudoTerminal pty_;
  Ptu46UnitModel unit_;
  std::mt19937 random_;
  std::string input_;
  std::vector<std::string> received_;
  size_t garbage_bytes_ = 0;
  int drop_replies_ = 0;
  bool silent_ = false;
  std::string refusal_;
  // A reply that waits: "A" until the axes stop, "R" until the reset sequence ends.
  enum class Waiting { kNothing, kMotion, kReset } waiting_ = Waiting::kNothing;
  std::string waiting_echo_;
  Seconds reset_start_{0};
  int reset_tokens_sent_ = 0;
  LoopThread loop_{"ptu-sim"};
};

}  // namespace robotd::drivers::ptu46
