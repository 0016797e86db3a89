#pragma once
// The small generated corridor sequence the recognition tests share: 320x240 frames past four
// opencv-doc photo posters and one distractor, with blur and illumination changes.
#include <cstdint>
#include <filesystem>
#include <string>

#include "tools/make_sequence/sequence_generator.h"

namespace robotd::test_support {

inline tools::SequenceGeneratorOptions SmallCorridorSequence(int frames, uint64_t seed) {
  tools::SequenceGeneratorOptions options;
  options.frames = frames;
  options.width_px = 320;
  options.height_px = 240;
  options.focal_length_px = 386;
  options.photo_dir = ROBOTD_OPENCV_DATA_DIR;
  options.objects = {"graf1.png", "box.png", "starry_night.jpg", "building.jpg"};
  options.distractors = {"smarties.png"};
  options.procedural_objects = {};
  options.poster_spacing_m = 1.4;
  options.model_longer_side_px = 320;
  options.blur_share = 0.25;
  options.illumination_share = 0.25;
  options.seed = seed;
  return options;
}

// The photos come from Debian's opencv-doc package; tests skip without them.
inline bool PhotosPresent() {
  return std::filesystem::exists(std::string(ROBOTD_OPENCV_DATA_DIR) + "/graf1.png");
}

}  // namespace robotd::test_support
