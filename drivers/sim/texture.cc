#include "drivers/sim/texture.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <stdexcept>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/logging.h"

namespace robotd::drivers::sim {
namespace {

// The power of two nearest to `size` on a log scale, so that resampling changes the image least.
int NearestPowerOfTwo(int size, int max_side_px) {
  int best = 1;
  while (best * 2 <= max_side_px && std::abs(std::log2(best * 2.0) - std::log2(size)) <
                                         std::abs(std::log2(static_cast<double>(best)) - std::log2(size))) {
    best *= 2;
  }
  return best;
}

cv::Vec3b Jitter(cv::Vec3b color, cv::RNG& rng, int amount) {
  cv::Vec3b out;
  for (int c = 0; c < 3; ++c) out[c] = cv::saturate_cast<uint8_t>(color[c] + rng.uniform(-amount, amount + 1));
  return out;
}

void AddNoise(cv::Mat& image, cv::RNG& rng, double sigma, double blur_px) {
  cv::Mat noise(image.size(), CV_16SC3);
  rng.fill(noise, cv::RNG::NORMAL, 0, sigma);
  if (blur_px > 0) cv::GaussianBlur(noise, noise, cv::Size(0, 0), blur_px);
  cv::Mat widened;
  image.convertTo(widened, CV_16SC3);
  widened += noise;
  widened.convertTo(image, CV_8UC3);
}

cv::Mat Plaster(const ProceduralSpec& spec, cv::RNG& rng) {
  cv::Mat image(spec.size_px, spec.size_px, CV_8UC3, cv::Scalar(spec.color_bgr));
  AddNoise(image, rng, 40, spec.size_px / 24.0);  // soft, low-contrast blotches
  AddNoise(image, rng, 3, 0);                     // fine grain
  return image;
}

cv::Mat Tiles(const ProceduralSpec& spec, cv::RNG& rng) {
  const int tiles = 4;
  const int cell = spec.size_px / tiles;
  cv::Mat image(spec.size_px, spec.size_px, CV_8UC3);
  for (int row = 0; row < tiles; ++row) {
    for (int col = 0; col < tiles; ++col) {
      image(cv::Rect(col * cell, row * cell, cell, cell)).setTo(cv::Scalar(Jitter(spec.color_bgr, rng, 12)));
    }
  }
  const cv::Scalar grout(spec.color_bgr[0] * 0.6, spec.color_bgr[1] * 0.6, spec.color_bgr[2] * 0.6);
  for (int i = 0; i < tiles; ++i) {
    cv::rectangle(image, cv::Rect(i * cell, 0, std::max(1, cell / 32), spec.size_px), grout, cv::FILLED);
    cv::rectangle(image, cv::Rect(0, i * cell, spec.size_px, std::max(1, cell / 32)), grout, cv::FILLED);
  }
  AddNoise(image, rng, 4, 0);
  return image;
}

cv::Mat Bricks(const ProceduralSpec& spec, cv::RNG& rng) {
  const int rows = 8;
  const int brick_h = spec.size_px / rows;
  const int brick_w = brick_h * 2;
  const cv::Scalar mortar(190, 190, 185);
  cv::Mat image(spec.size_px, spec.size_px, CV_8UC3, mortar);
  const int gap = std::max(1, brick_h / 8);
  for (int row = 0; row < rows; ++row) {
    const int shift = (row % 2) * brick_w / 2;
    for (int x = -brick_w; x < spec.size_px + brick_w; x += brick_w) {
      const cv::Rect brick(x + shift + gap / 2, row * brick_h + gap / 2, brick_w - gap, brick_h - gap);
      cv::rectangle(image, brick, cv::Scalar(Jitter(spec.color_bgr, rng, 20)), cv::FILLED);
    }
  }
  AddNoise(image, rng, 6, 0.7);
  return image;
}

cv::Mat Blobs(const ProceduralSpec& spec, cv::RNG& rng) {
  cv::Mat image(spec.size_px, spec.size_px, CV_8UC3, cv::Scalar(spec.color_bgr));
  // Shapes at several scales so that a scale-space detector finds structure at every octave.
  for (double scale = spec.size_px / 6.0; scale >= 2.0; scale /= 2.0) {
    const int count = static_cast<int>(spec.size_px * spec.size_px / (scale * scale * 12));
    for (int i = 0; i < count; ++i) {
      const cv::Point center(rng.uniform(0, spec.size_px), rng.uniform(0, spec.size_px));
      const cv::Scalar color(rng.uniform(0, 256), rng.uniform(0, 256), rng.uniform(0, 256));
      if (rng.uniform(0, 2) == 0) {
        const cv::Size axes(static_cast<int>(rng.uniform(0.5, 1.0) * scale), static_cast<int>(rng.uniform(0.3, 1.0) * scale));
        cv::ellipse(image, center, axes, rng.uniform(0.0, 180.0), 0, 360, color, cv::FILLED, cv::LINE_AA);
      } else {
        const int half = static_cast<int>(rng.uniform(0.4, 1.0) * scale);
        cv::rectangle(image, cv::Rect(center.x - half, center.y - half, 2 * half, half + 1), color, cv::FILLED);
      }
    }
  }
  return image;
}

}  // namespace

ProceduralKind ParseProceduralKind(const std::string& name) {
  for (ProceduralKind kind : {ProceduralKind::kSolid, ProceduralKind::kPlaster, ProceduralKind::kTiles,
                              ProceduralKind::kBricks, ProceduralKind::kBlobs}) {
    if (name == ProceduralKindName(kind)) return kind;
  }
  throw std::invalid_argument("no procedural texture named \"" + name +
                              "\" (known: solid, plaster, tiles, bricks, blobs)");
}

const char* ProceduralKindName(ProceduralKind kind) {
  switch (kind) {
    case ProceduralKind::kSolid: return "solid";
    case ProceduralKind::kPlaster: return "plaster";
    case ProceduralKind::kTiles: return "tiles";
    case ProceduralKind::kBricks: return "bricks";
    case ProceduralKind::kBlobs: return "blobs";
  }
  return "?";
}

cv::Mat MakeProceduralImage(const ProceduralSpec& spec) {
  if (spec.size_px < 8 || spec.size_px > 4096) throw std::invalid_argument("procedural texture size must be in [8, 4096]");
  cv::RNG rng(spec.seed);
  switch (spec.kind) {
    case ProceduralKind::kSolid: return cv::Mat(spec.size_px, spec.size_px, CV_8UC3, cv::Scalar(spec.color_bgr));
    case ProceduralKind::kPlaster: return Plaster(spec, rng);
    case ProceduralKind::kTiles: return Tiles(spec, rng);
    case ProceduralKind::kBricks: return Bricks(spec, rng);
    case ProceduralKind::kBlobs: return Blobs(spec, rng);
  }
  return {};
}

Texture MakeTexture(std::string name, std::string source, const cv::Mat& image, int max_side_px) {
  if (image.empty()) throw std::invalid_argument("texture \"" + name + "\": empty image");
  cv::Mat bgr;
  if (image.channels() == 1) {
    cv::cvtColor(image, bgr, cv::COLOR_GRAY2BGRA);
  } else if (image.channels() == 3) {
    cv::cvtColor(image, bgr, cv::COLOR_BGR2BGRA);
  } else {
    bgr = image;
  }
  if (bgr.depth() != CV_8U) bgr.convertTo(bgr, CV_8U);
  Texture texture;
  texture.name = std::move(name);
  texture.source = std::move(source);
  texture.aspect_ratio = static_cast<double>(bgr.cols) / bgr.rows;
  const cv::Size size(NearestPowerOfTwo(bgr.cols, max_side_px), NearestPowerOfTwo(bgr.rows, max_side_px));
  cv::Mat level;
  if (size == bgr.size()) {
    level = bgr.clone();
  } else {
    cv::resize(bgr, level, size, 0, 0, size.area() < bgr.size().area() ? cv::INTER_AREA : cv::INTER_CUBIC);
  }
  texture.levels.push_back(level);
  while (level.cols > 1 && level.rows > 1) {
    cv::Mat next;
    cv::resize(level, next, cv::Size(level.cols / 2, level.rows / 2), 0, 0, cv::INTER_AREA);
    texture.levels.push_back(next);
    level = next;
  }
  return texture;
}

Texture LoadTextureOrFallback(const std::string& name, const std::string& path, const ProceduralSpec& fallback) {
  cv::Mat image;
  if (std::filesystem::is_regular_file(path)) image = cv::imread(path, cv::IMREAD_COLOR);
  if (image.empty()) {
    Logger("sim")->warn("texture \"{}\": cannot read {}; using the procedural \"{}\" texture instead", name, path,
                        ProceduralKindName(fallback.kind));
    return MakeTexture(name, std::string("procedural:") + ProceduralKindName(fallback.kind),
                       MakeProceduralImage(fallback));
  }
  return MakeTexture(name, path, image);
}

}  // namespace robotd::drivers::sim
