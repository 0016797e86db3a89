// make_sequence: renders an annotated recognition test sequence from the simulated world (a
// corridor with object posters, distractors and occluding boxes; blur and illumination changes)
// for evaluate_recognition.
//   make_sequence --frames 120 --seed 1 out/seq1
// Writes out/seq1/sequence.json, frames/, models/ and world.toml. Exit: 0 written, 1 failure, 2 usage.
#include <CLI/CLI.hpp>
#include <iostream>

#include "core/tool_main.h"
#include "tools/make_sequence/sequence_generator.h"

int main(int argc, char** argv) {
  robotd::tools::SequenceGeneratorOptions options;
  std::string output;
  CLI::App app{"Render an annotated object-recognition sequence from the simulated world"};
  app.add_option("output", output, "Output folder (created)")->required();
  app.add_option("--frames", options.frames, "Number of frames (half out, half back)")
      ->check(CLI::Range(1, 100000));
  app.add_option("--width", options.width_px, "Frame width, pixels")->check(CLI::Range(32, 4096));
  app.add_option("--height", options.height_px, "Frame height, pixels")->check(CLI::Range(32, 4096));
  app.add_option("--focal", options.focal_length_px, "Focal length, pixels")->check(CLI::Range(1.0, 1e5));
  app.add_option("--photo-dir", options.photo_dir, "Folder of the object and distractor photos")
      ->check(CLI::ExistingDirectory);
  app.add_option("--objects", options.objects, "Photo file names of the objects (in --photo-dir)");
  app.add_option("--distractors", options.distractors, "Photo file names of clutter posters");
  app.add_option("--poster-spacing", options.poster_spacing_m,
                 "Poster centres along the corridor, metres (larger: more frames without an object)")
      ->check(CLI::Range(0.5, 100.0));
  app.add_option("--occluder-every", options.occluder_every, "A box in front of every n-th poster (0 = none)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--blur-share", options.blur_share, "Share of motion-blurred frames")
      ->check(CLI::Range(0.0, 1.0));
  app.add_option("--blur-px", options.blur_px, "Motion blur length, pixels")->check(CLI::Range(0.0, 100.0));
  app.add_option("--illumination-share", options.illumination_share, "Share of dark/over-exposed frames")
      ->check(CLI::Range(0.0, 1.0));
  app.add_option("--noise", options.noise_sigma, "Sensor noise, grey levels")->check(CLI::Range(0.0, 50.0));
  app.add_option("--pan", options.pan_deg, "Camera pan towards the left wall, degrees")
      ->check(CLI::Range(-90.0, 90.0));
  app.add_option("--max-view-angle", options.max_view_angle_deg,
                 "More oblique instances are flagged ignore, degrees")
      ->check(CLI::Range(0.0, 90.0));
  app.add_option("--seed", options.seed, "Seed of the layout, conditions and noise");
  CLI11_PARSE(app, argc, argv);
  return robotd::RunTool("make_sequence", [&] {
    const auto sequence = robotd::tools::GenerateSequence(options, output);
    size_t instances = 0, ignored = 0, occluded = 0;
    for (const auto& frame : sequence.frames)
      for (const auto& truth : frame.objects) {
        ++instances;
        ignored += truth.ignore;
        occluded += truth.conditions.occluded;
      }
    std::cout << "wrote " << output << "/sequence.json: " << sequence.frames.size() << " frames, "
              << sequence.objects.size() << " objects, " << instances << " instances (" << occluded
              << " occluded, " << ignored << " ignored)\n";
  });
}
