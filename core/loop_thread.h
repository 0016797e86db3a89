#pragma once
// One way to run a loop on a thread of its own (the server, the scheduler, the navigator, the
// PTU-46 supervisor, the P2OS link): start, request stop, wake, join, a heartbeat beaten before
// every step while it runs, and the loop's name in its logs (and as the thread's name in `top`).
//
// The owner supplies one step; the loop runs it until a stop is requested. A step that waits uses
// WaitFor, which returns early on Wake() or a stop request; a step that blocks in something else
// (poll()) registers a wake hook that interrupts it (an eventfd write). An exception escaping a
// step is logged with the loop's name and the loop goes on after a short pause: one bad request or
// device error must not take the thread down (the watchdog would only notice much later).
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <functional>
#include <mutex>
#include <string>
#include <thread>

#include "core/heartbeat.h"

namespace robotd {

class LoopThread {
 public:
  // `name`: the subsystem's logger and the heartbeat's name ("server", "ptu", ...).
  explicit LoopThread(std::string name);
  ~LoopThread();  // Stop()
  LoopThread(const LoopThread&) = delete;
  LoopThread& operator=(const LoopThread&) = delete;

  // Runs `step` on a new thread until a stop is requested, then `on_exit` (on that thread). May be
  // called again after Stop(). Throws std::logic_error while running.
  void Start(std::function<void()> step, std::function<void()> on_exit = {});
  // Asks the loop to end after the current step and wakes it. Thread-safe, idempotent.
  void RequestStop();
  // RequestStop(), then waits for the thread. Idempotent; never from the loop's own thread.
  void Stop();
  // Wakes the step waiting in WaitFor (a Wake() while nobody waits makes the next WaitFor return
  // at once, so a wake-up between "nothing to do" and waiting is never lost).
  void Wake();
  // For the step: waits until `timeout` passed, Wake() or a stop request; false when the loop
  // should end.
  bool WaitFor(std::chrono::duration<double> timeout);
  bool stop_requested() const { return stop_.load(); }
  // Called by Wake() and RequestStop(), for a step that blocks outside WaitFor. Set before Start.
  void SetWakeHook(std::function<void()> hook) { wake_hook_ = std::move(hook); }
  // For a long step (one goal): proof of progress between its parts.
  void Beat() { heartbeat_.Beat(); }
  bool running() const { return heartbeat_.running(); }
  const Heartbeat& heartbeat() const { return heartbeat_; }
  const std::string& name() const { return heartbeat_.name(); }

 private:
  void Run(const std::function<void()>& step, const std::function<void()>& on_exit);

  Heartbeat heartbeat_;
  std::atomic<bool> stop_{false};
  std::mutex mutex_;
  std::condition_variable wake_;
  bool woken_ = false;  // guarded by mutex_
  std::function<void()> wake_hook_;
  std::thread thread_;
};

}  // namespace robotd
