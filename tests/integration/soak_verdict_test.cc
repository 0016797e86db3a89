// The soak tool's verdict (tools/soak/soak_verdict.h): a flat run passes, a memory trend and a
// latency growth fail with the figures named, and too few samples are no verdict at all.
#include "tools/soak/soak_verdict.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <stdexcept>

namespace robotd::tools::soak {
namespace soak_verdict_test {

using ::testing::HasSubstr;

// RSS every 5 s over `duration_s`: `base` MiB plus `slope_per_10min`, with +-0.5 MiB of noise.
std::vector<TimedValue> Rss(double duration_s, double base, double slope_per_10min) {
  std::vector<TimedValue> samples;
  for (double t = 0; t < duration_s; t += 5) {
    const double noise = (static_cast<int>(t / 5) % 2 == 0) ? 0.5 : -0.5;
    samples.push_back({t, base + slope_per_10min * t / 600 + noise});
  }
  return samples;
}

// One request every 0.5 s, `first_ms` in the first half of the run and `last_ms` after it, every
// 50th an outlier 3x as slow (the p99).
std::vector<TimedValue> Latency(double duration_s, double first_ms, double last_ms) {
  std::vector<TimedValue> samples;
  int i = 0;
  for (double t = 0; t < duration_s; t += 0.5, ++i) {
    const double ms = t < duration_s / 2 ? first_ms : last_ms;
    samples.push_back({t, i % 50 == 0 ? 3 * ms : ms});
  }
  return samples;
}

TEST(SoakVerdict, AFlatRunPassesWithItsFigures) {
  const SoakVerdict verdict = JudgeSoak(Rss(600, 230, 0.5), Latency(600, 2, 2.5), 600, SoakBounds{});
  EXPECT_TRUE(verdict.flat()) << ::testing::PrintToString(verdict.problems);
  EXPECT_NEAR(verdict.rss_slope_mib_per_10min, 0.5, 0.2);
  EXPECT_NEAR(verdict.rss_max_mib, 230.5 + 0.5, 0.1);
  EXPECT_NEAR(verdict.first_fifth.p50_ms, 2, 1e-9);
  EXPECT_NEAR(verdict.last_fifth.p50_ms, 2.5, 1e-9);
  EXPECT_EQ(verdict.first_fifth.samples, 240u);
}

TEST(SoakVerdict, MemoryThatGrowsFailsWithTheSlope) {
  const SoakVerdict verdict = JudgeSoak(Rss(600, 230, 20), Latency(600, 2, 2), 600, SoakBounds{});
  ASSERT_EQ(verdict.problems.size(), 1u) << ::testing::PrintToString(verdict.problems);
  EXPECT_THAT(verdict.problems[0], HasSubstr("memory grows: RSS slope 20."));
  EXPECT_THAT(verdict.problems[0], HasSubstr("(bound 8.0)"));
  // The warm-up (the first fifth) does not count: a step there is not a trend.
  std::vector<TimedValue> step = Rss(600, 230, 0);
  for (TimedValue& sample : step) sample.value += sample.t_s < 100 ? 0 : 50;
  EXPECT_TRUE(JudgeSoak(step, Latency(600, 2, 2), 600, SoakBounds{}).flat());
}

TEST(SoakVerdict, LatencyGrowthBeyondRatioAndSlackFails) {
  // 2 ms to 10 ms (p99 6 to 30): within 2x plus the 25 ms slack, jitter of a shared machine.
  EXPECT_TRUE(JudgeSoak(Rss(600, 230, 0), Latency(600, 2, 10), 600, SoakBounds{}).flat());
  // 10 ms to 60 ms: p50 bound 2 x 10 + 25 = 45.
  const SoakVerdict verdict = JudgeSoak(Rss(600, 230, 0), Latency(600, 10, 60), 600, SoakBounds{});
  ASSERT_EQ(verdict.problems.size(), 2u) << ::testing::PrintToString(verdict.problems);
  EXPECT_THAT(verdict.problems[0],
              HasSubstr("latency grows: p50 60.0 ms in the last fifth, 10.0 in the first (bound 45.0)"));
  EXPECT_THAT(verdict.problems[1], HasSubstr("latency grows: p99 180.0 ms"));
}

TEST(SoakVerdict, TooFewSamplesAreNoVerdictAndBadBoundsAreRefused) {
  const SoakVerdict verdict = JudgeSoak(Rss(10, 230, 0), Latency(1, 2, 2), 600, SoakBounds{});
  EXPECT_FALSE(verdict.flat());
  EXPECT_THAT(::testing::PrintToString(verdict.problems), HasSubstr("too few memory samples"));
  EXPECT_THAT(::testing::PrintToString(verdict.problems), HasSubstr("too few latency samples"));
  SoakBounds bounds;
  bounds.max_latency_ratio = 0.5;
  EXPECT_THROW(JudgeSoak(Rss(600, 230, 0), Latency(600, 2, 2), 600, bounds), std::invalid_argument);
}

TEST(SoakVerdict, SlopeIsTheLeastSquaresSlope) {
  EXPECT_DOUBLE_EQ(SlopePerSecond({}), 0);
  EXPECT_DOUBLE_EQ(SlopePerSecond({{1, 5}, {1, 7}}), 0);  // one distinct time
  EXPECT_NEAR(SlopePerSecond({{0, 1}, {1, 3}, {2, 5}}), 2, 1e-12);
}

}  // namespace soak_verdict_test
}  // namespace robotd::tools::soak
