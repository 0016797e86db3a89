#include "core/loop_thread.h"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <stdexcept>

#include "support/wait_until.h"

namespace robotd {
namespace loop_thread_test {

using std::chrono::milliseconds;
using std::chrono::steady_clock;
using test_support::WaitUntil;

TEST(LoopThreadTest, RunsItsStepUntilStoppedAndBeatsWhileRunning) {
  LoopThread loop("test-loop");
  std::atomic<int> steps{0};
  std::atomic<bool> exited{false};
  EXPECT_FALSE(loop.running());
  loop.Start(
      [&] {
        ++steps;
        loop.WaitFor(milliseconds(1));
      },
      [&] { exited = true; });
  EXPECT_TRUE(loop.running());
  EXPECT_TRUE(WaitUntil([&] { return steps.load() > 5; }, 5));
  EXPECT_LT(loop.heartbeat().SecondsSinceBeat(), 1.0);
  EXPECT_EQ(loop.name(), "test-loop");
  loop.Stop();
  EXPECT_TRUE(exited);
  EXPECT_FALSE(loop.running());
  const int after_stop = steps;
  std::this_thread::sleep_for(milliseconds(20));
  EXPECT_EQ(steps, after_stop);
}

TEST(LoopThreadTest, WakeAndStopEndAWaitAtOnce) {
  LoopThread loop("test-loop");
  std::atomic<int> waits{0};
  loop.Start([&] {
    loop.WaitFor(std::chrono::seconds(30));
    ++waits;
  });
  std::this_thread::sleep_for(milliseconds(20));
  const auto start = steady_clock::now();
  loop.Wake();
  EXPECT_TRUE(WaitUntil([&] { return waits.load() >= 1; }, 5));
  loop.Stop();
  EXPECT_LT(steady_clock::now() - start, std::chrono::seconds(5));
}

TEST(LoopThreadTest, AWakeBeforeTheWaitIsNotLost) {
  LoopThread loop("test-loop");
  std::atomic<bool> returned_early{false};
  std::atomic<bool> done{false};
  loop.Start([&] {
    if (done) {
      loop.WaitFor(milliseconds(5));
      return;
    }
    loop.Wake();  // as if another thread woke the loop between its check and its wait
    const auto start = steady_clock::now();
    loop.WaitFor(std::chrono::seconds(30));
    returned_early = steady_clock::now() - start < std::chrono::seconds(5);
    done = true;
  });
  EXPECT_TRUE(WaitUntil([&] { return done.load(); }, 10));
  loop.Stop();
  EXPECT_TRUE(returned_early);
}

TEST(LoopThreadTest, AThrowingStepIsLoggedAndTheLoopGoesOn) {
  LoopThread loop("test-loop");
  std::atomic<int> steps{0};
  loop.Start([&] {
    if (++steps == 1) throw std::runtime_error("one bad step");
    loop.WaitFor(milliseconds(1));
  });
  EXPECT_TRUE(WaitUntil([&] { return steps.load() >= 3; }, 5));
  loop.Stop();
}

TEST(LoopThreadTest, StartsAgainAfterStopAndRefusesToStartTwice) {
  LoopThread loop("test-loop");
  std::atomic<int> steps{0};
  auto step = [&] {
    ++steps;
    loop.WaitFor(milliseconds(1));
  };
  loop.Start(step);
  EXPECT_THROW(loop.Start(step), std::logic_error);
  loop.Stop();
  loop.Stop();  // idempotent
  const int first = steps;
  loop.Start(step);
  EXPECT_TRUE(WaitUntil([&] { return steps.load() > first; }, 5));
  loop.Stop();
}

TEST(LoopThreadTest, TheWakeHookInterruptsAStepThatBlocksElsewhere) {
  LoopThread loop("test-loop");
  std::atomic<int> hooks{0};
  loop.SetWakeHook([&] { ++hooks; });
  loop.Start([&] { loop.WaitFor(milliseconds(5)); });
  loop.Wake();
  loop.Stop();  // RequestStop calls it too
  EXPECT_GE(hooks.load(), 2);
}

}  // namespace loop_thread_test
}  // namespace robotd
