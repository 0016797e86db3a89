#pragma once
// Images that cover the surfaces of the simulated world: real photographs (Debian's opencv-doc
// examples, or a user's own) with a mip pyramid, and procedural patterns used only as a fallback
// when a photograph is missing.
#include <cstdint>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace robotd::drivers::sim {

struct Texture {
  std::string name;
  std::string source;            // the file it came from, or "procedural:<kind>"
  double aspect_ratio = 1;       // width / height of the original image (posters keep it)
  // CV_8UC4 BGRx (the fourth byte is padding so a texel is one 32-bit load), continuous;
  // levels[0] has power-of-two sides (so repeating needs only a mask), each next level half the
  // size of the one before, down to one pixel on the shorter side.
  std::vector<cv::Mat> levels;
};

// Builds a texture from any BGR (or gray) image: resamples it to the nearest power-of-two sides
// (at most `max_side_px`) and computes its mip pyramid.
Texture MakeTexture(std::string name, std::string source, const cv::Mat& image, int max_side_px = 1024);

enum class ProceduralKind { kSolid, kPlaster, kTiles, kBricks, kBlobs };

// "solid", "plaster", "tiles", "bricks", "blobs"; throws std::invalid_argument for anything else.
ProceduralKind ParseProceduralKind(const std::string& name);
const char* ProceduralKindName(ProceduralKind kind);

struct ProceduralSpec {
  ProceduralKind kind = ProceduralKind::kBlobs;  // blobs: textured enough for feature detectors
  cv::Vec3b color_bgr{200, 200, 200};            // base colour
  uint64_t seed = 1;                             // the same seed gives the same image
  int size_px = 256;                             // side of the square image
};

cv::Mat MakeProceduralImage(const ProceduralSpec& spec);

// Loads `path` as a texture; when the file is missing or unreadable, logs a warning through the
// "sim" logger and returns the procedural texture `fallback` instead (the world stays usable).
Texture LoadTextureOrFallback(const std::string& name, const std::string& path, const ProceduralSpec& fallback);

}  // namespace robotd::drivers::sim
