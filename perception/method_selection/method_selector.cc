#include "perception/method_selection/method_selector.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "core/binary_format.h"
#include "core/enum_names.h"
#include "core/options_check.h"

namespace robotd::perception {

namespace method_selector {

constexpr char kMagic[] = "RBDSELQT";
constexpr uint32_t kFormatVersion = 1;
// The DoG count of the DoG set runs at the frame's own resolution (1/4 of the doubled pyramid's
// work; the count only has to order frames, not to match a database).
constexpr double kDogFirstOctaveScale = 1.0;

constexpr EnumName<AttributeSet> kSetNames[] = {{AttributeSet::kMeanStd, "MS"},
                                                {AttributeSet::kMeanStdEntropy, "MSE"},
                                                {AttributeSet::kMeanStdDog, "DoG"}};
constexpr EnumName<AttributeImage> kImageNames[] = {{AttributeImage::kFull, "full"},
                                                    {AttributeImage::kReduced, "10x10"}};
constexpr EnumName<SelectorDecision> kDecisionNames[] = {{SelectorDecision::kDiscard, "discard"},
                                                         {SelectorDecision::kSift, "sift"},
                                                         {SelectorDecision::kVocabularyTree, "vt"}};
constexpr EnumName<FrameLabel> kLabelNames[] = {{FrameLabel::kBackground, "background"},
                                                {FrameLabel::kSift, "sift"},
                                                {FrameLabel::kVocabularyTree, "vt"},
                                                {FrameLabel::kUnrecognized, "unrecognized"}};

void WriteStage(BinaryWriter& writer, const QClassifier& stage) {
  writer.Put<int32_t>(stage.default_class());
  writer.Put<double>(stage.reward());
  writer.Put<double>(stage.gamma());
  writer.Put<double>(stage.class1_weight());
  writer.PutVector(stage.q_values());
  writer.PutVector(stage.reward_signs());
}

QClassifier ReadStage(BinaryReader& reader, const std::vector<int>& bins, const char* name) {
  const int32_t default_class = reader.Get<int32_t>();
  const double reward = reader.Get<double>();
  const double gamma = reader.Get<double>();
  const double class1_weight = reader.Get<double>();
  std::vector<double> q = reader.GetVector<double>();
  std::vector<int8_t> signs = reader.GetVector<int8_t>();
  try {
    return QClassifier::FromStored(bins, default_class, reward, gamma, class1_weight, std::move(q),
                                   std::move(signs));
  } catch (const std::invalid_argument& error) {
    reader.Fail(std::string(name) + " stage: " + error.what());
  }
}

}  // namespace method_selector

const char* AttributeSetName(AttributeSet set) { return NameIn(method_selector::kSetNames, set); }
const char* AttributeImageName(AttributeImage image) { return NameIn(method_selector::kImageNames, image); }
const char* DecisionName(SelectorDecision decision) {
  return NameIn(method_selector::kDecisionNames, decision);
}
const char* FrameLabelName(FrameLabel label) { return NameIn(method_selector::kLabelNames, label); }
std::optional<AttributeSet> ParseAttributeSet(std::string_view name) {
  return ValueIn(method_selector::kSetNames, name);
}
std::optional<AttributeImage> ParseAttributeImage(std::string_view name) {
  return ValueIn(method_selector::kImageNames, name);
}
const std::vector<AttributeSet>& AllAttributeSets() {
  static const std::vector<AttributeSet> sets{AttributeSet::kMeanStd, AttributeSet::kMeanStdEntropy,
                                              AttributeSet::kMeanStdDog};
  return sets;
}

std::vector<double> SelectorAttributes(const ImageAttributes& attributes, AttributeSet set,
                                       AttributeImage image) {
  const IntensityStatistics& statistics =
      image == AttributeImage::kFull ? attributes.full : attributes.reduced;
  std::vector<double> values{statistics.mean, statistics.stddev};
  if (set == AttributeSet::kMeanStdEntropy) values.push_back(statistics.entropy_bits);
  if (set == AttributeSet::kMeanStdDog) {
    if (attributes.dog_count < 0)
      throw std::invalid_argument(
          "SelectorAttributes: the DoG set needs the DoG count (computed with count_dog)");
    values.push_back(std::log1p(static_cast<double>(attributes.dog_count)));
  }
  return values;
}

int AttributeAxis::BinOf(double value) const {
  const double position = (value - low) / (high - low) * bins;
  if (!(position >= 0)) return 0;  // also NaN
  return std::min(bins - 1, static_cast<int>(position));
}

void MethodSelectorOptions::Check() const {
  OptionsCheck("MethodSelectorOptions")
      .InRange("bins", bins, 2, 256)
      .InRange("range_margin", range_margin, 0, 1)
      .InRange("reduced_side_px", reduced_side_px, 2, 64)
      .InRange("analyse_weight", analyse_weight, 0.01, 100);
  learning.Check();
}

ImageAttributeOptions SelectorAttributeOptions(AttributeSet set, int reduced_side_px) {
  ImageAttributeOptions options;
  options.reduced_side_px = reduced_side_px;
  options.count_dog = set == AttributeSet::kMeanStdDog;
  options.dog.first_octave_scale = method_selector::kDogFirstOctaveScale;
  return options;
}

ImageAttributeOptions MethodSelector::attribute_options() const {
  return SelectorAttributeOptions(attributes_, reduced_side_px_);
}

MethodSelector MethodSelector::Train(const std::vector<SelectorSample>& samples,
                                     const MethodSelectorOptions& options, SelectorTrainingReport* report) {
  options.Check();
  if (samples.empty()) throw std::invalid_argument("MethodSelector::Train: no training samples");
  MethodSelector selector;
  selector.attributes_ = options.attributes;
  selector.image_ = options.image;
  selector.reduced_side_px_ = options.reduced_side_px;
  std::vector<std::vector<double>> values;
  for (const SelectorSample& sample : samples)
    values.push_back(SelectorAttributes(sample.attributes, options.attributes, options.image));
  const size_t dimensions = values.front().size();
  std::vector<int> bins;
  for (size_t axis = 0; axis < dimensions; ++axis) {
    double low = values.front()[axis], high = low;
    for (const auto& v : values) low = std::min(low, v[axis]), high = std::max(high, v[axis]);
    const double margin = std::max(options.range_margin * (high - low), 1e-3);
    selector.axes_.push_back({low - margin, high + margin, options.bins});
    bins.push_back(options.bins);
  }
  // Stage 1 defaults to analysing and stage 2 to SIFT (the cheaper, more precise method here) in
  // the unreachable case of equal values.
  selector.discard_stage_ = QClassifier(bins, /*default_class=*/1);
  selector.method_stage_ = QClassifier(bins, /*default_class=*/0);
  std::vector<ClassSample> discard_samples, method_samples;
  SelectorTrainingReport local;
  for (size_t i = 0; i < samples.size(); ++i) {
    std::vector<int> coordinates;
    for (size_t axis = 0; axis < dimensions; ++axis)
      coordinates.push_back(selector.axes_[axis].BinOf(values[i][axis]));
    const int cell = selector.discard_stage_.CellOf(coordinates);
    switch (samples[i].label) {
      case FrameLabel::kBackground:
        ++local.background;
        discard_samples.push_back({cell, 0});
        break;
      case FrameLabel::kSift:
        ++local.sift;
        discard_samples.push_back({cell, 1});
        method_samples.push_back({cell, 0});
        break;
      case FrameLabel::kVocabularyTree:
        ++local.vocabulary_tree;
        discard_samples.push_back({cell, 1});
        method_samples.push_back({cell, 1});
        break;
      case FrameLabel::kUnrecognized:
        ++local.unrecognized;
        discard_samples.push_back({cell, 1});
        break;
    }
  }
  QLearningOptions stage_options = options.learning;
  local.discard_stage = selector.discard_stage_.Train(discard_samples, stage_options, options.analyse_weight);
  stage_options.seed = options.learning.seed + 1;  // the stages draw independent walks
  local.method_stage = selector.method_stage_.Train(method_samples, stage_options);
  if (report != nullptr) *report = local;
  return selector;
}

int MethodSelector::CellOf(const ImageAttributes& attributes) const {
  const std::vector<double> values = SelectorAttributes(attributes, attributes_, image_);
  std::vector<int> coordinates;
  for (size_t axis = 0; axis < axes_.size(); ++axis) coordinates.push_back(axes_[axis].BinOf(values[axis]));
  return discard_stage_.CellOf(coordinates);
}

bool MethodSelector::Analyse(const ImageAttributes& attributes) const {
  return discard_stage_.Classify(CellOf(attributes)) == 1;
}

SelectorDecision MethodSelector::Method(const ImageAttributes& attributes) const {
  return method_stage_.Classify(CellOf(attributes)) == 1 ? SelectorDecision::kVocabularyTree
                                                         : SelectorDecision::kSift;
}

SelectorDecision MethodSelector::Select(const ImageAttributes& attributes) const {
  const int cell = CellOf(attributes);
  if (discard_stage_.Classify(cell) == 0) return SelectorDecision::kDiscard;
  return method_stage_.Classify(cell) == 1 ? SelectorDecision::kVocabularyTree : SelectorDecision::kSift;
}

SelectorDecision MethodSelector::Select(const cv::Mat& frame) const {
  return Select(ComputeImageAttributes(frame, attribute_options()));
}

std::string MethodSelector::Describe() const {
  std::ostringstream out;
  out << AttributeSetName(attributes_) << " " << AttributeImageName(image_) << ", ";
  for (size_t axis = 0; axis < axes_.size(); ++axis) out << (axis ? " x " : "") << axes_[axis].bins;
  out << " cells";
  return out.str();
}

void MethodSelector::Write(const std::filesystem::path& path) const {
  BinaryWriter writer;
  writer.Put<uint8_t>(static_cast<uint8_t>(attributes_));
  writer.Put<uint8_t>(static_cast<uint8_t>(image_));
  writer.Put<int32_t>(reduced_side_px_);
  writer.Put<double>(method_selector::kDogFirstOctaveScale);
  writer.Put<uint32_t>(static_cast<uint32_t>(axes_.size()));
  for (const AttributeAxis& axis : axes_) {
    writer.Put<double>(axis.low);
    writer.Put<double>(axis.high);
    writer.Put<int32_t>(axis.bins);
  }
  method_selector::WriteStage(writer, discard_stage_);
  method_selector::WriteStage(writer, method_stage_);
  WriteContainer(path, std::string_view(method_selector::kMagic, 8), method_selector::kFormatVersion,
                 writer.bytes());
}

MethodSelector MethodSelector::Read(const std::filesystem::path& path) {
  const std::string payload =
      ReadContainer(path, std::string_view(method_selector::kMagic, 8), {method_selector::kFormatVersion});
  BinaryReader reader(payload, path.string());
  MethodSelector selector;
  const uint8_t set = reader.Get<uint8_t>();
  const uint8_t image = reader.Get<uint8_t>();
  if (set > static_cast<uint8_t>(AttributeSet::kMeanStdDog))
    reader.Fail("unknown attribute set " + std::to_string(set));
  if (image > static_cast<uint8_t>(AttributeImage::kReduced))
    reader.Fail("unknown attribute image " + std::to_string(image));
  selector.attributes_ = static_cast<AttributeSet>(set);
  selector.image_ = static_cast<AttributeImage>(image);
  selector.reduced_side_px_ = reader.Get<int32_t>();
  if (selector.reduced_side_px_ < 2 || selector.reduced_side_px_ > 64)
    reader.Fail("reduced side " + std::to_string(selector.reduced_side_px_) + " px out of range");
  if (reader.Get<double>() != method_selector::kDogFirstOctaveScale)
    reader.Fail("DoG count taken with another first octave scale");
  const uint32_t axis_count = reader.Get<uint32_t>();
  const uint32_t expected_axes = selector.attributes_ == AttributeSet::kMeanStd ? 2 : 3;
  if (axis_count != expected_axes)
    reader.Fail(std::to_string(axis_count) + " attribute axes, the " +
                AttributeSetName(selector.attributes_) + " set has " + std::to_string(expected_axes));
  std::vector<int> bins;
  for (uint32_t a = 0; a < axis_count; ++a) {
    AttributeAxis axis;
    axis.low = reader.Get<double>();
    axis.high = reader.Get<double>();
    axis.bins = reader.Get<int32_t>();
    if (!(axis.high > axis.low) || !std::isfinite(axis.low) || !std::isfinite(axis.high) || axis.bins < 2 ||
        axis.bins > 256)
      reader.Fail("attribute axis " + std::to_string(a) + " has a bad range or bin count");
    selector.axes_.push_back(axis);
    bins.push_back(axis.bins);
  }
  selector.discard_stage_ = method_selector::ReadStage(reader, bins, "discard");
  selector.method_stage_ = method_selector::ReadStage(reader, bins, "method");
  if (reader.remaining() != 0) reader.Fail(std::to_string(reader.remaining()) + " bytes after the table");
  return selector;
}

}  // namespace robotd::perception
