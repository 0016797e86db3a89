#include <gtest/gtest.h>

#include <random>

#include "perception/method_selection/q_classifier.h"
#include "support/error_of.h"

namespace robotd::perception {
namespace method_selection_q_classifier_test {

using test_support::CheckErrorOf;

// Class 0 on the left half of a 16 x 16 grid, class 1 on the right, a few scattered samples each.
std::vector<ClassSample> HalvesSamples(const QClassifier& grid, uint64_t seed, int count) {
  std::mt19937_64 random(seed);
  std::vector<ClassSample> samples;
  for (int i = 0; i < count; ++i) {
    const int x = static_cast<int>(random() % 16), y = static_cast<int>(random() % 16);
    samples.push_back({grid.CellOf({y, x}), x >= 8 ? 1 : 0});
  }
  return samples;
}

TEST(QClassifierTest, LearnsASeparableLabellingIncludingCellsWithoutSamples) {
  QClassifier classifier({16, 16});
  const std::vector<ClassSample> samples = HalvesSamples(classifier, 5, 40);
  const QTrainingReport report = classifier.Train(samples, {});
  EXPECT_TRUE(report.converged);
  EXPECT_LT(report.last_max_delta, QLearningOptions{}.tolerance);
  std::vector<bool> sampled(classifier.cell_count(), false);
  for (const ClassSample& s : samples) sampled[s.cell] = true;
  int unsampled = 0, unsampled_right = 0, sampled_right = 0, sampled_count = 0;
  for (int cell = 0; cell < classifier.cell_count(); ++cell) {
    const int x = classifier.CoordinatesOf(cell)[1];
    // Only columns with a clear side: the boundary columns 7, 8 may go either way when the
    // nearest samples are far.
    if (x == 7 || x == 8) continue;
    const bool right = classifier.Classify(cell) == (x >= 8 ? 1 : 0);
    if (sampled[cell]) {
      ++sampled_count;
      sampled_right += right;
    } else {
      ++unsampled;
      unsampled_right += right;
    }
  }
  EXPECT_EQ(sampled_right, sampled_count);  // every labelled cell keeps its label
  EXPECT_GE(unsampled_right, 0.9 * unsampled) << unsampled_right << " of " << unsampled;
}

TEST(QClassifierTest, UpdateActionsPropagateTheRewardToNeighboursDiscountedByGamma) {
  QClassifier classifier({16, 16});
  // One sample of class 1 at (3, 3), one of class 0 at (12, 12).
  const QTrainingReport report =
      classifier.Train({{classifier.CellOf({3, 3}), 1}, {classifier.CellOf({12, 12}), 0}}, {});
  ASSERT_TRUE(report.converged);
  // Along the row away from the sample, the value of arriving decays by gamma per cell (the
  // optimal policy walks straight back), so its ratio is gamma up to the convergence tolerance.
  for (int x = 4; x <= 8; ++x) {
    const double nearer = classifier.ArrivalValue(classifier.CellOf({3, x - 1}), 1);
    const double farther = classifier.ArrivalValue(classifier.CellOf({3, x}), 1);
    EXPECT_GT(nearer, farther);
    EXPECT_NEAR(farther / nearer, 0.9, 0.01) << "x " << x;
  }
  // The sample's own cell pays the reward, so arriving there is worth 10 more than the neighbour's
  // discounted value: the bounce between the two is 10 / (1 - gamma^2) = 52.6.
  EXPECT_NEAR(classifier.ArrivalValue(classifier.CellOf({3, 3}), 1), 10 / (1 - 0.81), 0.5);
  EXPECT_EQ(classifier.Classify(classifier.CellOf({2, 5})), 1);  // nearer the class-1 sample
  EXPECT_EQ(classifier.Classify(classifier.CellOf({13, 9})), 0);
  EXPECT_EQ(classifier.Classify(classifier.CellOf({3, 3})), 1);
  EXPECT_EQ(classifier.Classify(classifier.CellOf({12, 12})), 0);
}

TEST(QClassifierTest, AClassWeightMovesTheBoundaryTowardsTheOtherClass) {
  const auto count_class1 = [](double weight) {
    QClassifier classifier({16, 16});
    classifier.Train({{classifier.CellOf({8, 3}), 1}, {classifier.CellOf({8, 12}), 0}}, {}, weight);
    int ones = 0;
    for (int x = 0; x < 16; ++x) ones += classifier.Classify(classifier.CellOf({8, x}));
    return ones;
  };
  // Along the row, values fall by gamma per cell from each sample: without a weight the cells
  // nearer the class-1 sample at x = 3 are class 1 (x <= 7). Weight 2 is worth
  // log 2 / log(1 / 0.9) = 6.6 cells of distance: class 1 while (x - 3) - (12 - x) < 6.6, x <= 10.
  EXPECT_EQ(count_class1(1), 8);
  EXPECT_EQ(count_class1(2), 11);
}

TEST(QClassifierTest, ThreeAxesUseSixNeighbours) {
  QClassifier classifier({6, 6, 6});
  EXPECT_EQ(classifier.action_count(), 6);
  const QTrainingReport report =
      classifier.Train({{classifier.CellOf({1, 1, 1}), 1}, {classifier.CellOf({4, 4, 4}), 0}}, {});
  EXPECT_TRUE(report.converged);
  EXPECT_EQ(classifier.Classify(classifier.CellOf({0, 1, 2})), 1);
  EXPECT_EQ(classifier.Classify(classifier.CellOf({5, 4, 3})), 0);
  // Only the third axis separates these two from the samples.
  EXPECT_GT(classifier.ArrivalValue(classifier.CellOf({1, 1, 2}), 1),
            classifier.ArrivalValue(classifier.CellOf({1, 1, 3}), 1));
}

TEST(QClassifierTest, SameSeedSameTableOtherSeedSameClassification) {
  QClassifier a({16, 16}), b({16, 16}), c({16, 16});
  const std::vector<ClassSample> samples = HalvesSamples(a, 9, 20);
  QLearningOptions options;
  options.seed = 3;
  a.Train(samples, options);
  b.Train(samples, options);
  options.seed = 4;
  c.Train(samples, options);
  EXPECT_EQ(a.q_values(), b.q_values());
  EXPECT_NE(a.q_values(), c.q_values());
  int differing = 0;
  for (int cell = 0; cell < a.cell_count(); ++cell) differing += a.Classify(cell) != c.Classify(cell);
  // Both converged to the same fixed point within the tolerance: ties aside, the same classes.
  EXPECT_LE(differing, 2);
}

TEST(QClassifierTest, StopsUnconvergedAfterMaxEpochs) {
  QClassifier classifier({16, 16});
  QLearningOptions options;
  options.max_epochs = 3;
  const QTrainingReport report = classifier.Train(HalvesSamples(classifier, 1, 10), options);
  EXPECT_FALSE(report.converged);
  EXPECT_EQ(report.epochs, 3);
  EXPECT_GT(report.last_max_delta, options.tolerance);
}

TEST(QClassifierTest, AClassWithoutSamplesGetsNoCell) {
  QClassifier classifier({8, 8}, /*default_class=*/1);
  classifier.Train({{classifier.CellOf({2, 2}), 0}, {classifier.CellOf({6, 5}), 0}}, {});
  for (int cell = 0; cell < classifier.cell_count(); ++cell) EXPECT_EQ(classifier.Classify(cell), 0) << cell;
  QClassifier empty({8, 8}, /*default_class=*/1);
  EXPECT_TRUE(empty.Train({}, {}).converged);
  EXPECT_EQ(empty.Classify(0), 1);
}

TEST(QClassifierTest, OptionsAndGridAreChecked) {
  QLearningOptions options;
  options.gamma = 1;
  EXPECT_EQ(CheckErrorOf(options), "QLearningOptions.gamma: must be in [0, 1), got 1");
  options = {};
  options.alpha = 0;
  EXPECT_EQ(CheckErrorOf(options), "QLearningOptions.alpha: must be in (0, 1], got 0");
  EXPECT_THROW(QClassifier({16}), std::invalid_argument);
  EXPECT_THROW(QClassifier({16, 1}), std::invalid_argument);
  QClassifier classifier({4, 4});
  EXPECT_THROW(classifier.Train({{16, 0}}, {}), std::invalid_argument);
  EXPECT_THROW(QClassifier::FromStored({4, 4}, 0, 10, 0.9, 1, {1.0}, {}), std::invalid_argument);
  // A stored grid of 256^3 cells with a few values is refused, before the grid is allocated (the
  // table fuzzer's seed huge-grid-few-values took over 30 s when it was built and filled first).
  EXPECT_THROW(QClassifier::FromStored({256, 256, 256}, 0, 10, 0.9, 1, {1.0, 2.0}, {0, 0}), std::invalid_argument);
  // A stored table that fills its grid loads.
  const QClassifier loaded =
      QClassifier::FromStored({2, 2}, 1, 10, 0.9, 1, std::vector<double>(2 * 4 * 4, 0.5), std::vector<int8_t>(8, 0));
  EXPECT_EQ(loaded.q_values().size(), 32u);
}

}  // namespace method_selection_q_classifier_test
}  // namespace robotd::perception
