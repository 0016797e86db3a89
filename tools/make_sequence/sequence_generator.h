#pragma once
// Annotated test sequences from the simulated world (drivers/sim): a corridor whose walls carry
// textured posters (the objects, plus distractor photos that are not in the database) and a few
// boxes standing in front of some of them (occlusion); the robot drives down the corridor and
// back with the camera panned towards a wall. Ground-truth boxes come from the renderer's exact
// geometry: every poster is sampled on a grid, each sample projected and ray-cast for visibility.
// Frame conditions (Table 5.5): motion blur, illumination change (dark or over-exposed frames);
// occlusion comes from the boxes.
#include <cstdint>
#include <filesystem>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "drivers/sim/world.h"
#include "perception/evaluation/annotated_sequence.h"

namespace robotd::tools {

// Photos of opencv-doc (Debian package opencv-doc) used when no list is given.
std::vector<std::string> DefaultObjectPhotos();
std::vector<std::string> DefaultDistractorPhotos();

// An object whose poster is a procedural pattern (drivers/sim/texture.h): the poorly textured
// and repetitively textured object groups of thesis Table 5.6.
struct ProceduralObject {
  std::string name;
  std::string kind;  // "plaster" (almost no texture), "bricks", "tiles" (repetitive), "solid"
  cv::Vec3b color_rgb{160, 160, 160};
  std::string category;  // "untextured" or "repetitive"
};

std::vector<ProceduralObject> DefaultProceduralObjects();

struct SequenceGeneratorOptions {
  int frames = 120;                     // half driving east, half driving back west
  int width_px = 640, height_px = 480;  // thesis: 640x480 (ch. 5.1)
  double focal_length_px = 772.5;       // 45 degrees horizontal field of view at 640 px
  std::string photo_dir = "/usr/share/doc/opencv-doc/examples/data";
  std::vector<std::string> objects = DefaultObjectPhotos();          // file names in photo_dir
  std::vector<std::string> distractors = DefaultDistractorPhotos();  // clutter, not in the database
  std::vector<ProceduralObject> procedural_objects = DefaultProceduralObjects();
  double corridor_width_m = 4.0;  // the robot drives on the centre line, 2 m from each wall
  double poster_spacing_m = 1.6;  // centre to centre along a wall
  double poster_width_m = 0.9;    // tall photos get narrower posters (height <= max)
  double poster_max_height_m = 1.0;
  double poster_bottom_m = 0.8;
  int occluder_every = 3;                                  // a box in front of every n-th poster (0 = none)
  double pan_deg = 65;                                     // camera pan towards the left wall
  double pan_swing_deg = 15;                               // +- sinusoidal sweep around pan_deg
  double blur_share = 0.25;                                // share of frames with motion blur
  double blur_px = 9;                                      // blur length
  double illumination_share = 0.2;                         // share of frames with an illumination change
  double dark_brightness = 0.35, bright_brightness = 2.2;  // alternating shadow / highlight
  double noise_sigma = 1.5;                                // grey levels (sim camera default)
  int model_longer_side_px = 640;  // model images (thesis 5.2: 640x480 training images)
  // Annotation: an instance is occluded below this visible share of its in-frame samples, and
  // ignored (neither expected nor a false positive) when smaller than min_box_area_px, when less
  // than min_visible_share of the whole poster is visible, or when seen more obliquely than
  // max_view_angle_deg (SIFT is not robust to large viewpoint change, thesis 5.4).
  double occluded_below_share = 0.85;
  double min_box_area_px = 2500;
  double min_visible_share = 0.3;
  double max_view_angle_deg = 65;
  uint64_t seed = 1;

  void Check() const;  // throws std::invalid_argument naming the field
};

// The poster of one object or distractor in the world.
struct PlacedPoster {
  std::string name;
  std::string photo;         // full path; empty for a procedural object
  cv::Mat procedural_image;  // the pattern of a procedural object (its model image)
  std::string category = "textured";
  bool is_object = true;  // false: distractor
  cv::Point2d from, to;   // front face (offset off the wall), floor plane
  double bottom_m = 0, top_m = 0;
};

struct GeneratedWorld {
  drivers::sim::World world;
  std::string world_toml;
  std::vector<PlacedPoster> posters;
  double corridor_length_m = 0;
};

// Builds the corridor world (throws std::invalid_argument for bad options or unreadable photos).
GeneratedWorld BuildSequenceWorld(const SequenceGeneratorOptions& options);

// Renders the frames into output_dir/frames, writes the model images into output_dir/models,
// the world file and output_dir/sequence.json; returns the sequence as written.
perception::AnnotatedSequence GenerateSequence(const SequenceGeneratorOptions& options,
                                               const std::filesystem::path& output_dir);

}  // namespace robotd::tools
