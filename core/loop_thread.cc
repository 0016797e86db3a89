#include "core/loop_thread.h"

#include <pthread.h>

#include <stdexcept>

#include "core/logging.h"

namespace robotd {
namespace loop_thread {

// After an exception escaped a step: long enough not to spin on a persistent fault, short
// enough that the heartbeat stays well inside the watchdog's 2 s.
constexpr std::chrono::milliseconds kErrorPause{100};

}  // namespace loop_thread

LoopThread::LoopThread(std::string name) : heartbeat_(std::move(name)) {}

LoopThread::~LoopThread() { Stop(); }

void LoopThread::Start(std::function<void()> step, std::function<void()> on_exit) {
  if (thread_.joinable()) throw std::logic_error("loop " + name() + " started twice");
  stop_.store(false);
  {
    std::lock_guard lock(mutex_);
    woken_ = false;
  }
  heartbeat_.SetRunning(true);
  thread_ = std::thread([this, step = std::move(step), on_exit = std::move(on_exit)] { Run(step, on_exit); });
}

void LoopThread::Run(const std::function<void()>& step, const std::function<void()>& on_exit) {
  // Linux limits thread names to 15 characters.
  ::pthread_setname_np(::pthread_self(), name().substr(0, 15).c_str());
  auto log = Logger(name());
  log->debug("{} loop started", name());
  while (!stop_.load()) {
    heartbeat_.Beat();
    try {
      step();
    } catch (const std::exception& error) {
      log->error("{} loop: {}", name(), error.what());
      WaitFor(loop_thread::kErrorPause);
    }
  }
  if (on_exit) on_exit();
  log->debug("{} loop stopped", name());
}

void LoopThread::RequestStop() {
  stop_.store(true);
  Wake();
}

void LoopThread::Stop() {
  RequestStop();
  if (thread_.joinable()) thread_.join();
  heartbeat_.SetRunning(false);
}

void LoopThread::Wake() {
  {
    std::lock_guard lock(mutex_);
    woken_ = true;
  }
  wake_.notify_all();
  if (wake_hook_) wake_hook_();
}

bool LoopThread::WaitFor(std::chrono::duration<double> timeout) {
  std::unique_lock lock(mutex_);
  wake_.wait_for(lock, timeout, [this] { return woken_ || stop_.load(); });
  woken_ = false;
  return !stop_.load();
}

}  // namespace robotd
