#include <gtest/gtest.h>

#include <random>

#include "core/atomic_file.h"
#include "core/binary_format.h"
#include "perception/method_selection/method_selector.h"
#include "support/error_of.h"
#include "support/temp_dir.h"

namespace robotd::perception {
namespace method_selection_method_selector_test {

using test_support::CheckErrorOf;
using test_support::ErrorOf;

// Small grids keep the tests fast (the 3-D table trains in well under a second).
MethodSelectorOptions SmallGrid() {
  MethodSelectorOptions options;
  options.bins = 8;
  return options;
}

// Synthetic frames: background is flat (low deviation), SIFT frames are richly textured (high
// entropy), vocabulary-tree frames are contrasted but poor in grey levels (repetitive patterns:
// high deviation, low entropy). Mean and deviation alone cannot tell SIFT from VT frames.
std::vector<SelectorSample> SyntheticSamples(uint64_t seed, int per_class) {
  std::mt19937_64 random(seed);
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<SelectorSample> samples;
  for (int i = 0; i < per_class; ++i) {
    for (FrameLabel label : {FrameLabel::kBackground, FrameLabel::kSift, FrameLabel::kVocabularyTree}) {
      SelectorSample sample;
      sample.label = label;
      IntensityStatistics& s = sample.attributes.reduced;
      s.mean = 90 + 80 * u(random);
      if (label == FrameLabel::kBackground) {
        s.stddev = 2 + 12 * u(random);
        s.entropy_bits = 1 + 2 * u(random);
      } else {
        s.stddev = 35 + 30 * u(random);
        s.entropy_bits = label == FrameLabel::kSift ? 6.2 + 1.2 * u(random) : 4.0 + 1.2 * u(random);
      }
      sample.attributes.full = s;
      sample.attributes.dog_count = label == FrameLabel::kBackground ? 5 : 800;
      samples.push_back(sample);
    }
  }
  return samples;
}

double Accuracy(const MethodSelector& selector, const std::vector<SelectorSample>& samples, bool stage2) {
  int right = 0, total = 0;
  for (const SelectorSample& sample : samples) {
    if (stage2 && sample.label == FrameLabel::kBackground) continue;
    ++total;
    if (stage2) {
      right +=
          selector.Method(sample.attributes) ==
          (sample.label == FrameLabel::kSift ? SelectorDecision::kSift : SelectorDecision::kVocabularyTree);
    } else {
      right += selector.Analyse(sample.attributes) == (sample.label != FrameLabel::kBackground);
    }
  }
  return static_cast<double>(right) / total;
}

TEST(MethodSelectorTest, LearnsBothStagesOfASeparableLabellingOnHeldOutFrames) {
  const std::vector<SelectorSample> training = SyntheticSamples(1, 40), held_out = SyntheticSamples(2, 40);
  SelectorTrainingReport report;
  const MethodSelector mse = MethodSelector::Train(training, SmallGrid(), &report);
  EXPECT_TRUE(report.discard_stage.converged);
  EXPECT_TRUE(report.method_stage.converged);
  EXPECT_EQ(report.background, 40u);
  EXPECT_EQ(report.sift, 40u);
  EXPECT_EQ(mse.axes().size(), 3u);
  EXPECT_GE(Accuracy(mse, held_out, false), 0.97);
  EXPECT_GE(Accuracy(mse, held_out, true), 0.9);
  // Without the entropy, stage 2 has nothing to go on (the thesis' point about attribute sets).
  MethodSelectorOptions ms_options = SmallGrid();
  ms_options.attributes = AttributeSet::kMeanStd;
  const MethodSelector ms = MethodSelector::Train(training, ms_options);
  EXPECT_EQ(ms.axes().size(), 2u);
  EXPECT_GE(Accuracy(ms, held_out, false), 0.97);
  EXPECT_LT(Accuracy(ms, held_out, true), 0.75);
  int discarded = 0;
  for (const SelectorSample& sample : held_out)
    discarded += mse.Select(sample.attributes) == SelectorDecision::kDiscard;
  EXPECT_NEAR(discarded, 40, 2);
}

TEST(MethodSelectorTest, TheDogSetNeedsTheCountAndSelectOnAFrameComputesIt) {
  MethodSelectorOptions options = SmallGrid();
  options.attributes = AttributeSet::kMeanStdDog;
  const MethodSelector selector = MethodSelector::Train(SyntheticSamples(3, 10), options);
  EXPECT_TRUE(selector.attribute_options().count_dog);
  ImageAttributes without_count;
  EXPECT_THROW(selector.Select(without_count), std::invalid_argument);
  cv::Mat flat(120, 160, CV_8UC1, cv::Scalar(128));
  EXPECT_EQ(selector.Select(flat), SelectorDecision::kDiscard);  // flat: std 0, no DoG point
  EXPECT_FALSE(SelectorAttributeOptions(AttributeSet::kMeanStdEntropy).count_dog);
}

TEST(MethodSelectorTest, OptionsAreChecked) {
  MethodSelectorOptions options;
  options.bins = 1;
  EXPECT_EQ(CheckErrorOf(options), "MethodSelectorOptions.bins: must be in [2, 256], got 1");
  options = {};
  options.learning.tolerance = 0;
  EXPECT_EQ(CheckErrorOf(options), "QLearningOptions.tolerance: must be > 0, got 0");
  EXPECT_THROW(MethodSelector::Train({}, {}), std::invalid_argument);
}

TEST(MethodSelectorTest, WriteReadKeepsEveryDecisionAndTheDiscretization) {
  test_support::TempDir dir;
  const MethodSelector trained = MethodSelector::Train(SyntheticSamples(4, 20), SmallGrid());
  const auto path = dir.path() / "selector.rsel";
  trained.Write(path);
  const MethodSelector loaded = MethodSelector::Read(path);
  EXPECT_EQ(loaded.attributes(), trained.attributes());
  EXPECT_EQ(loaded.image(), trained.image());
  ASSERT_EQ(loaded.axes().size(), trained.axes().size());
  for (size_t a = 0; a < loaded.axes().size(); ++a) {
    EXPECT_EQ(loaded.axes()[a].low, trained.axes()[a].low);
    EXPECT_EQ(loaded.axes()[a].high, trained.axes()[a].high);
    EXPECT_EQ(loaded.axes()[a].bins, trained.axes()[a].bins);
  }
  EXPECT_EQ(loaded.discard_stage().q_values(), trained.discard_stage().q_values());
  for (int cell = 0; cell < trained.method_stage().cell_count(); ++cell) {
    EXPECT_EQ(loaded.discard_stage().Classify(cell), trained.discard_stage().Classify(cell));
    EXPECT_EQ(loaded.method_stage().Classify(cell), trained.method_stage().Classify(cell));
  }
  EXPECT_EQ(loaded.Describe(), "MSE 10x10, 8 x 8 x 8 cells");
}

TEST(MethodSelectorTest, CorruptTruncatedOrForeignFilesAreRejectedWithNameAndReason) {
  test_support::TempDir dir;
  const auto path = dir.path() / "selector.rsel";
  MethodSelector::Train(SyntheticSamples(5, 10), SmallGrid()).Write(path);
  std::string bytes = ReadWholeFile(path);

  const auto corrupt = dir.path() / "corrupt.rsel";
  std::string flipped = bytes;
  flipped[flipped.size() / 2] ^= 0x40;
  WriteFileAtomically(corrupt, flipped);
  std::string error = ErrorOf<FileError>([&] { MethodSelector::Read(corrupt); });
  EXPECT_NE(error.find(corrupt.string()), std::string::npos) << error;
  EXPECT_NE(error.find("checksum"), std::string::npos) << error;

  const auto truncated = dir.path() / "truncated.rsel";
  WriteFileAtomically(truncated, bytes.substr(0, bytes.size() - 100));
  error = ErrorOf<FileError>([&] { MethodSelector::Read(truncated); });
  EXPECT_NE(error.find(truncated.string()), std::string::npos) << error;
  EXPECT_NE(error.find("truncated"), std::string::npos) << error;

  const auto missing = dir.path() / "missing.rsel";
  error = ErrorOf<FileError>([&] { MethodSelector::Read(missing); });
  EXPECT_NE(error.find(missing.string()), std::string::npos) << error;

  // A valid container whose payload does not fit the format: an MS table with three axes.
  const auto inconsistent = dir.path() / "inconsistent.rsel";
  BinaryWriter writer;
  writer.Put<uint8_t>(0);  // MS
  writer.Put<uint8_t>(1);  // 10x10
  writer.Put<int32_t>(10);
  writer.Put<double>(1.0);
  writer.Put<uint32_t>(3);
  WriteContainer(inconsistent, "RBDSELQT", 1, writer.bytes());
  error = ErrorOf<FileError>([&] { MethodSelector::Read(inconsistent); });
  EXPECT_NE(error.find(inconsistent.string()), std::string::npos) << error;
  EXPECT_NE(error.find("3 attribute axes, the MS set has 2"), std::string::npos) << error;

  const auto foreign = dir.path() / "foreign.rsel";
  WriteContainer(foreign, "RBDOTHER", 1, "x");
  error = ErrorOf<FileError>([&] { MethodSelector::Read(foreign); });
  EXPECT_NE(error.find("wrong magic"), std::string::npos) << error;
}

}  // namespace method_selection_method_selector_test
}  // namespace robotd::perception
