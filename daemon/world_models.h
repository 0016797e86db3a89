#pragma once
// Object models for the simulated world, so recognition works out of the box (issue 15): every
// photograph the world stretches once over a surface (posters, box sides) becomes one object,
// named after its texture ("starry_night"), modelled from the original photo file at <= 640 px
// (thesis 5.2 "Training Image Size": one good 640x480 photo per object). The daemon builds the
// files that are missing when it starts on the simulated robot, on its model thread.
#include <filesystem>
#include <string>
#include <vector>

#include "core/cancellation.h"
#include "daemon/recognition_models.h"
#include "drivers/sim/world.h"
#include "perception/vocabulary_tree/vocabulary_recognizer_training.h"

namespace robotd {

// One image per photographed, non-repeating texture of `world` (in texture order); textures
// whose file cannot be read (or that are procedural) are left out.
std::vector<perception::LabelledImage> WorldModelImages(const drivers::sim::World& world,
                                                        int max_side_px = 640);

struct WorldModelBuild {
  std::vector<std::filesystem::path> written;  // the files built (empty: nothing was missing)
  size_t objects = 0;
  double seconds = 0;
};

// Builds the model files `options.policy` needs that do not exist yet under `data_dir`, written
// atomically. The SIFT database uses the DoG at the frame's own resolution (first_octave_scale 1,
// recorded in the file, format 3): 3.9x less CPU per frame at recall within 0.01
// (docs/features.md "DoG speed"). Throws on failure (no photo, a write error), and
// robotd::Cancelled when `stop` turns true (checked between posters and during the vocabulary
// tree's training, so a daemon shutting down does not wait for the build); a cancelled build
// writes no file.
WorldModelBuild BuildMissingWorldModels(const drivers::sim::World& world, const RecognitionOptions& options,
                                        const std::filesystem::path& data_dir,
                                        const StopRequested& stop = {});

}  // namespace robotd
