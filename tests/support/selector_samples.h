#pragma once
// Labelled frame attributes the method selector trains on, for its stored table in tests and in
// the fuzz corpus generator: `per_label` frames of each label, seeded, kept apart by their
// attributes (background: few features, low contrast; SIFT: the highest gradient).
#include <cstdint>
#include <random>
#include <vector>

#include "perception/method_selection/method_selector.h"

namespace robotd::test_support {

inline std::vector<perception::SelectorSample> SeparableSelectorSamples(int per_label, uint64_t seed) {
  std::mt19937_64 random(seed);
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<perception::SelectorSample> samples;
  for (int i = 0; i < per_label; ++i) {
    for (auto label : {perception::FrameLabel::kBackground, perception::FrameLabel::kSift,
                       perception::FrameLabel::kVocabularyTree}) {
      perception::SelectorSample sample;
      sample.label = label;
      sample.attributes.reduced = {90 + 80 * u(random), label == perception::FrameLabel::kBackground ? 5.0 : 50.0,
                                   label == perception::FrameLabel::kSift ? 6.5 : 4.0};
      sample.attributes.full = sample.attributes.reduced;
      sample.attributes.dog_count = label == perception::FrameLabel::kBackground ? 5 : 800;
      samples.push_back(sample);
    }
  }
  return samples;
}

}  // namespace robotd::test_support
