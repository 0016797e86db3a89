#include "tools/make_sequence/sequence_generator.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <random>
#include <sstream>
#include <stdexcept>

#include "core/atomic_file.h"
#include "core/options_check.h"
#include "drivers/sim/camera_effects.h"
#include "drivers/sim/camera_mount.h"
#include "drivers/sim/renderer.h"
#include "drivers/sim/world_file.h"

namespace robotd::tools {
namespace {

namespace sim = drivers::sim;
constexpr double kDeg = std::numbers::pi / 180.0;

std::string Stem(const std::string& file) { return std::filesystem::path(file).stem().string(); }

std::string Point(cv::Point2d p) {
  std::ostringstream out;
  out << "[" << p.x << ", " << p.y << "]";
  return out.str();
}

// The exact part of the image a poster covers, and what is known about its visibility.
struct PosterView {
  bool seen = false;
  cv::Rect2d box;
  bool occluded = false;
  bool ignore = false;
};

PosterView ViewPoster(const sim::World& world, const PlacedPoster& poster, const sim::CameraPose& camera,
                      const sim::RenderOptions& render, const SequenceGeneratorOptions& options) {
  PosterView view;
  const cv::Point2d along = poster.to - poster.from;
  const cv::Point2d unit = along * (1.0 / cv::norm(along));
  const cv::Point2d normal(unit.y, -unit.x);  // the front: right of from -> to
  const cv::Point2d camera_xy(camera.position_m.x, camera.position_m.y);
  if ((camera_xy - poster.from).dot(normal) <= 0) return view;  // seen from behind
  const cv::Point2d center_xy = (poster.from + poster.to) * 0.5;
  const cv::Point3d center(center_xy.x, center_xy.y, (poster.bottom_m + poster.top_m) / 2);
  const cv::Vec3d to_camera(camera.position_m.x - center.x, camera.position_m.y - center.y,
                            camera.position_m.z - center.z);
  const double view_angle =
      std::acos(std::clamp(to_camera.dot(cv::Vec3d(normal.x, normal.y, 0)) / cv::norm(to_camera), -1.0, 1.0));

  constexpr int kColumns = 41, kRows = 31;
  int in_frame = 0, visible = 0;
  double min_x = 1e9, min_y = 1e9, max_x = -1e9, max_y = -1e9;
  const cv::Rect2d frame(0, 0, render.width_px - 1, render.height_px - 1);
  for (int r = 0; r < kRows; ++r)
    for (int c = 0; c < kColumns; ++c) {
      const double u = static_cast<double>(c) / (kColumns - 1), v = static_cast<double>(r) / (kRows - 1);
      const cv::Point2d xy = poster.from + along * u;
      const cv::Point3d point(xy.x, xy.y, poster.bottom_m + (poster.top_m - poster.bottom_m) * v);
      cv::Point2d pixel;
      if (!sim::ProjectPoint(camera, render, point, &pixel)) continue;
      if (pixel.x < 0 || pixel.y < 0 || pixel.x > frame.width || pixel.y > frame.height) continue;
      ++in_frame;
      const cv::Vec3d ray(point.x - camera.position_m.x, point.y - camera.position_m.y,
                          point.z - camera.position_m.z);
      const double distance = cv::norm(ray);
      if (sim::DistanceAlongRay(world, camera.position_m, ray) < distance - 0.01) continue;  // hidden
      ++visible;
      min_x = std::min(min_x, pixel.x), max_x = std::max(max_x, pixel.x);
      min_y = std::min(min_y, pixel.y), max_y = std::max(max_y, pixel.y);
    }
  if (visible == 0) return view;
  view.seen = true;
  view.occluded = visible < options.occluded_below_share * in_frame;
  view.box = cv::Rect2d(min_x, min_y, max_x - min_x, max_y - min_y);
  if (!view.occluded) {
    // Unoccluded: the exact projected outline clipped to the frame.
    std::vector<cv::Point2f> quad;
    for (const auto& [u, z] : {std::pair{0.0, poster.top_m}, std::pair{1.0, poster.top_m},
                               std::pair{1.0, poster.bottom_m}, std::pair{0.0, poster.bottom_m}}) {
      const cv::Point2d xy = poster.from + along * u;
      cv::Point2d pixel;
      if (!sim::ProjectPoint(camera, render, {xy.x, xy.y, z}, &pixel)) break;
      quad.emplace_back(static_cast<float>(pixel.x), static_cast<float>(pixel.y));
    }
    if (quad.size() == 4) {
      const std::vector<cv::Point2f> rect{{0, 0},
                                          {float(frame.width), 0},
                                          {float(frame.width), float(frame.height)},
                                          {0, float(frame.height)}};
      std::vector<cv::Point2f> clipped;
      if (cv::intersectConvexConvex(quad, rect, clipped) > 0) {
        double x0 = frame.width, y0 = frame.height, x1 = 0, y1 = 0;
        for (const cv::Point2f& p : clipped) {
          x0 = std::min(x0, double(p.x)), x1 = std::max(x1, double(p.x));
          y0 = std::min(y0, double(p.y)), y1 = std::max(y1, double(p.y));
        }
        x0 = std::max(x0, 0.0), y0 = std::max(y0, 0.0), x1 = std::min(x1, frame.width),
        y1 = std::min(y1, frame.height);
        view.box = cv::Rect2d(x0, y0, x1 - x0, y1 - y0);
      }
    }
  }
  if (!(view.box.width > 0) || !(view.box.height > 0)) {  // a sliver at the frame edge
    view.seen = false;
    return view;
  }
  const double visible_share = static_cast<double>(visible) / (kColumns * kRows);
  view.ignore = view.box.area() < options.min_box_area_px || visible_share < options.min_visible_share ||
                view_angle > options.max_view_angle_deg * kDeg;
  return view;
}

}  // namespace

std::vector<std::string> DefaultObjectPhotos() {
  return {"graf1.png",   "box.png",   "starry_night.jpg", "building.jpg", "fruits.jpg", "baboon.jpg",
          "leuvenA.jpg", "aero1.jpg", "butterfly.jpg",    "messi5.jpg",   "home.jpg",   "board.jpg"};
}

std::vector<ProceduralObject> DefaultProceduralObjects() {
  return {{"plain_board", "plaster", {90, 120, 170}, "untextured"},
          {"brick_panel", "bricks", {170, 90, 60}, "repetitive"}};
}

std::vector<std::string> DefaultDistractorPhotos() {
  return {"smarties.png", "HappyFish.jpg", "squirrel_cls.jpg", "ela_original.jpg"};
}

void SequenceGeneratorOptions::Check() const {
  OptionsCheck("SequenceGeneratorOptions")
      .AtLeast("frames", frames, 1)
      .AtLeast("width_px", width_px, 32)
      .AtLeast("height_px", height_px, 32)
      .Positive("focal_length_px", focal_length_px)
      .That(!objects.empty(), "objects", "must not be empty")
      .AtLeast("corridor_width_m", corridor_width_m, 1.5)
      .Positive("poster_width_m", poster_width_m)
      .That(poster_spacing_m > poster_width_m, "poster_spacing_m",
            "must exceed poster_width_m (" + FormatOptionNumber(poster_width_m) + "), got " +
                FormatOptionNumber(poster_spacing_m))
      .Positive("poster_max_height_m", poster_max_height_m)
      .AtLeast("occluder_every", occluder_every, 0)
      .InRange("blur_share", blur_share, 0, 1)
      .AtLeast("blur_px", blur_px, 0)
      .InRange("illumination_share", illumination_share, 0, 1)
      .Positive("dark_brightness", dark_brightness)
      .Positive("bright_brightness", bright_brightness)
      .AtLeast("noise_sigma", noise_sigma, 0)
      .AtLeast("model_longer_side_px", model_longer_side_px, 16)
      .InRange("occluded_below_share", occluded_below_share, 0, 1)
      .AtLeast("min_box_area_px", min_box_area_px, 0)
      .InRange("min_visible_share", min_visible_share, 0, 1)
      .InRange("max_view_angle_deg", max_view_angle_deg, 0, 90);
}

GeneratedWorld BuildSequenceWorld(const SequenceGeneratorOptions& options) {
  options.Check();
  GeneratedWorld generated;
  std::mt19937_64 random(options.seed);
  struct Entry {
    std::string photo;
    bool is_object;
    int procedural = -1;  // index into options.procedural_objects
  };
  std::vector<Entry> entries;
  for (const std::string& photo : options.objects) entries.push_back({photo, true});
  for (size_t p = 0; p < options.procedural_objects.size(); ++p) {
    const std::string& kind = options.procedural_objects[p].kind;
    sim::ParseProceduralKind(kind);  // throws std::invalid_argument naming a bad kind
    std::uniform_int_distribution<size_t> at(0, entries.size());
    entries.insert(entries.begin() + static_cast<std::ptrdiff_t>(at(random)),
                   Entry{"", true, static_cast<int>(p)});
  }
  // Distractors go to random places among the objects.
  for (const std::string& photo : options.distractors) {
    std::uniform_int_distribution<size_t> at(0, entries.size());
    entries.insert(entries.begin() + static_cast<std::ptrdiff_t>(at(random)), Entry{photo, false});
  }
  const double width = options.corridor_width_m;
  const int per_wall = static_cast<int>((entries.size() + 1) / 2);
  const double length = 2.0 + per_wall * options.poster_spacing_m;
  generated.corridor_length_m = length;

  std::ostringstream toml;
  toml << "# Generated by robotd make_sequence: a corridor with object posters (docs/sift_recognition.md)\n"
       << "name = \"recognition_corridor\"\nceiling_height_m = 2.6\n\n"
       << "[textures.plaster]\nprocedural = \"plaster\"\ncolor = [214, 208, 196]\n\n"
       << "[textures.floor]\nprocedural = \"tiles\"\ncolor = [150, 140, 130]\n\n"
       << "[textures.ceiling]\nprocedural = \"plaster\"\ncolor = [235, 235, 235]\n\n"
       << "[textures.crate]\nprocedural = \"plaster\"\ncolor = [120, 96, 70]\n\n";
  std::vector<cv::Mat> images(entries.size());
  for (size_t i = 0; i < entries.size(); ++i) {
    if (entries[i].procedural >= 0) {
      const ProceduralObject& object = options.procedural_objects[entries[i].procedural];
      sim::ProceduralSpec spec;
      spec.kind = sim::ParseProceduralKind(object.kind);
      spec.color_bgr = cv::Vec3b(object.color_rgb[2], object.color_rgb[1], object.color_rgb[0]);
      spec.seed = 1000 + i;
      spec.size_px = 256;
      images[i] = sim::MakeProceduralImage(spec);
      toml << "[textures.poster" << i << "]\nprocedural = \"" << object.kind << "\"\ncolor = ["
           << int(object.color_rgb[0]) << ", " << int(object.color_rgb[1]) << ", " << int(object.color_rgb[2])
           << "]\nseed = " << spec.seed << "\nsize_px = " << spec.size_px << "\n\n";
      continue;
    }
    const std::string path = (std::filesystem::path(options.photo_dir) / entries[i].photo).string();
    images[i] = cv::imread(path, cv::IMREAD_COLOR);
    if (images[i].empty()) throw std::invalid_argument("make_sequence: cannot read photo " + path);
    toml << "[textures.poster" << i << "]\nfile = \"" << path << "\"\n\n";
  }
  toml << "[floor]\ntexture = \"floor\"\n\n[ceiling]\ntexture = \"ceiling\"\n\n"
       << "[[walls]]\nname = \"corridor\"\npoints = [[0, 0], [" << length << ", 0], [" << length << ", "
       << width << "], [0, " << width << "]]\nclosed = true\ntexture = \"plaster\"\ntile_m = 1.5\n\n";
  for (size_t i = 0; i < entries.size(); ++i) {
    const cv::Mat& photo = images[i];
    const double aspect = static_cast<double>(photo.cols) / photo.rows;
    double poster_width = options.poster_width_m, poster_height = poster_width / aspect;
    if (poster_height > options.poster_max_height_m) {
      poster_height = options.poster_max_height_m;
      poster_width = poster_height * aspect;
    }
    const bool north = i % 2 == 0;
    const double center_x = 1.0 + options.poster_spacing_m * (static_cast<double>(i / 2) + 0.5);
    PlacedPoster poster;
    if (entries[i].procedural >= 0) {
      const ProceduralObject& object = options.procedural_objects[entries[i].procedural];
      poster.name = object.name;
      poster.category = object.category;
      poster.procedural_image = images[i];
    } else {
      poster.name = entries[i].is_object ? Stem(entries[i].photo) : "distractor_" + Stem(entries[i].photo);
      poster.photo = (std::filesystem::path(options.photo_dir) / entries[i].photo).string();
    }
    poster.is_object = entries[i].is_object;
    const cv::Point2d from =
        north ? cv::Point2d(center_x - poster_width / 2, width) : cv::Point2d(center_x + poster_width / 2, 0);
    const cv::Point2d to =
        north ? cv::Point2d(center_x + poster_width / 2, width) : cv::Point2d(center_x - poster_width / 2, 0);
    const cv::Point2d normal(0, north ? -1 : 1);
    constexpr double kOffset = 0.01;  // the world file's default offset_m
    poster.from = from + normal * kOffset;
    poster.to = to + normal * kOffset;
    poster.bottom_m = options.poster_bottom_m;
    poster.top_m = options.poster_bottom_m + poster_height;
    toml << "[[posters]]\nname = \"" << poster.name << "\"\ntexture = \"poster" << i
         << "\"\nfrom = " << Point(from) << "\nto = " << Point(to) << "\nbottom_m = " << poster.bottom_m
         << "\nheight_m = " << poster_height << "\n\n";
    if (options.occluder_every > 0 &&
        static_cast<int>(i) % options.occluder_every == options.occluder_every - 1) {
      const cv::Point2d center = cv::Point2d(center_x, north ? width : 0) + normal * 0.55;
      toml << "[[boxes]]\nname = \"crate" << i << "\"\ntexture = \"crate\"\ncenter = " << Point(center)
           << "\nsize_m = [" << poster_width * 1.1 << ", 0.35, 1.05]\n\n";
    }
    generated.posters.push_back(poster);
  }
  toml << "[[spots]]\nname = \"start\"\nposition = [0.8, " << width / 2 << "]\n";
  generated.world_toml = toml.str();
  generated.world = sim::ParseWorld(generated.world_toml, "recognition_corridor.toml", options.photo_dir);
  return generated;
}

perception::AnnotatedSequence GenerateSequence(const SequenceGeneratorOptions& options,
                                               const std::filesystem::path& output_dir) {
  const GeneratedWorld generated = BuildSequenceWorld(options);
  std::filesystem::create_directories(output_dir / "frames");
  std::filesystem::create_directories(output_dir / "models");
  WriteFileAtomically(output_dir / "world.toml", generated.world_toml);

  perception::AnnotatedSequence sequence;
  sequence.name = "sim corridor (seed " + std::to_string(options.seed) + ")";
  sequence.base_dir = output_dir;
  for (const PlacedPoster& poster : generated.posters) {
    if (!poster.is_object) continue;
    cv::Mat photo =
        poster.photo.empty() ? poster.procedural_image : cv::imread(poster.photo, cv::IMREAD_COLOR);
    const double factor =
        std::min(1.0, static_cast<double>(options.model_longer_side_px) / std::max(photo.cols, photo.rows));
    if (factor < 1) cv::resize(photo, photo, cv::Size(), factor, factor, cv::INTER_AREA);
    const std::string model = "models/" + poster.name + ".png";
    if (!cv::imwrite((output_dir / model).string(), photo))
      throw FileError("cannot write " + (output_dir / model).string());
    sequence.objects.push_back({poster.name, {model}, poster.category});
  }

  sim::RenderOptions render;
  render.width_px = options.width_px;
  render.height_px = options.height_px;
  render.focal_length_px = options.focal_length_px;
  sim::CameraEffects effects(cv::Size(options.width_px, options.height_px), options.seed);
  std::mt19937_64 random(options.seed * 7919 + 17);
  std::uniform_real_distribution<double> unit(0, 1);
  const double length = generated.corridor_length_m;
  const int outward = (options.frames + 1) / 2;
  int illumination_count = 0;
  for (int f = 0; f < options.frames; ++f) {
    const bool back = f >= outward;
    const int leg_frames = back ? options.frames - outward : outward;
    const int k = back ? f - outward : f;
    const double t = leg_frames <= 1 ? 0.5 : static_cast<double>(k) / (leg_frames - 1);
    drivers::Pose2D base;
    base.y_m = options.corridor_width_m / 2;
    base.x_m = back ? length - 0.8 - t * (length - 1.6) : 0.8 + t * (length - 1.6);
    base.theta_rad = back ? std::numbers::pi : 0;
    const double pan =
        (options.pan_deg + options.pan_swing_deg * std::sin(2 * std::numbers::pi * f / 17.0)) * kDeg;
    const sim::CameraPose camera = sim::CameraPoseFor(base, {pan, 0.0}, sim::CameraMount{});

    perception::AnnotatedFrame frame;
    frame.sequence = static_cast<uint64_t>(f);
    frame.conditions.blurred = unit(random) < options.blur_share;
    frame.conditions.illumination = unit(random) < options.illumination_share;
    sim::RenderOptions frame_render = render;
    if (frame.conditions.illumination)
      frame_render.brightness =
          (illumination_count++ % 2 == 0) ? options.dark_brightness : options.bright_brightness;
    cv::Mat image = sim::RenderView(generated.world, camera, frame_render);
    if (frame.conditions.blurred) sim::ApplyMotionBlur(image, {options.blur_px, 0.0});
    if (options.noise_sigma > 0) effects.AddNoise(image, options.noise_sigma);
    char name[32];
    std::snprintf(name, sizeof name, "frames/frame_%04d.png", f);
    frame.image = name;
    if (!cv::imwrite((output_dir / frame.image).string(), image))
      throw FileError("cannot write " + (output_dir / frame.image).string());

    for (const PlacedPoster& poster : generated.posters) {
      if (!poster.is_object) continue;
      const PosterView view = ViewPoster(generated.world, poster, camera, render, options);
      if (!view.seen) continue;
      perception::GroundTruthObject truth;
      truth.object = poster.name;
      truth.box = view.box;
      truth.conditions = frame.conditions;
      truth.conditions.occluded = view.occluded;
      truth.ignore = view.ignore;
      frame.objects.push_back(std::move(truth));
    }
    sequence.frames.push_back(std::move(frame));
  }
  perception::WriteAnnotatedSequence(output_dir / "sequence.json", sequence);
  return sequence;
}

}  // namespace robotd::tools
