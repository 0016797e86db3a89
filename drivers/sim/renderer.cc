#include "drivers/sim/renderer.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/options_check.h"

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace robotd::drivers::sim {
namespace {

// Geometry of one frame. A pixel (u, v) looks along d = a(v) F0 + (cx - u) L + c(v) Z, where F0
// and L are the horizontal forward and left directions of the panned camera and
//   a(v) = f cos(tilt) + (v - cy) sin(tilt),   c(v) = f sin(tilt) - (v - cy) cos(tilt).
// Its horizontal direction is r(s) = F0 + s L with s = (cx - u) / a(v) (the tangent of its azimuth
// relative to the optical axis), and a point at horizontal parameter lambda (C + lambda r) lies
// at height cz + lambda c / a. So which wall a pixel sees depends on s only, and the intersection
// with a wall is two products and one division per pixel.

constexpr float kInfinity = std::numeric_limits<float>::infinity();
constexpr double kNearM = 1e-3;  // surfaces closer than this to the optical centre are clipped

double Cross(cv::Point2d p, cv::Point2d q) { return p.x * q.y - p.y * q.x; }

double PointSegmentDistance(cv::Point2d p, cv::Point2d a, cv::Point2d b) {
  const cv::Point2d ab = b - a;
  const double length2 = ab.dot(ab);
  const double t = length2 > 0 ? std::clamp((p - a).dot(ab) / length2, 0.0, 1.0) : 0.0;
  const cv::Point2d d = p - (a + ab * t);
  return std::sqrt(d.dot(d));
}

struct LevelView {
  const uint8_t* data = nullptr;
  int width = 0, height = 0;
  size_t step = 0;
};

struct TextureView {
  std::vector<LevelView> levels;
  float width0 = 0, height0 = 0;  // level 0 size in texels
};

std::vector<TextureView> ViewTextures(const World& world) {
  std::vector<TextureView> views(world.textures.size());
  for (size_t i = 0; i < world.textures.size(); ++i) {
    const Texture& texture = world.textures[i];
    if (texture.levels.empty()) throw std::invalid_argument("texture \"" + texture.name + "\" has no image");
    for (const cv::Mat& level : texture.levels) {
      if (level.type() != CV_8UC4 || !level.isContinuous() || !std::has_single_bit(static_cast<unsigned>(level.cols)) ||
          !std::has_single_bit(static_cast<unsigned>(level.rows))) {
        throw std::invalid_argument("texture \"" + texture.name + "\": levels must be continuous CV_8UC4 with power-of-two sides (use MakeTexture)");
      }
      views[i].levels.push_back({level.data, level.cols, level.rows, level.step[0]});
    }
    views[i].width0 = static_cast<float>(texture.levels[0].cols);
    views[i].height0 = static_cast<float>(texture.levels[0].rows);
  }
  return views;
}

// floor(log2(x)) for x >= 1 from the float's exponent bits; 0 below 1.
int MipLevel(float footprint_texels, int level_count) {
  if (!(footprint_texels > 1.0f)) return 0;
  const int exponent = static_cast<int>((std::bit_cast<uint32_t>(footprint_texels) >> 23) & 0xff) - 127;
  return std::min(exponent, level_count - 1);
}

// Blends two BGRx texels, two channels per multiply: weight_b in [0, 256].
[[gnu::always_inline]] inline uint32_t Lerp(uint32_t a, uint32_t b, uint32_t weight_b) {
  const uint32_t weight_a = 256 - weight_b;
  const uint32_t red_blue = (((a & 0x00ff00ffu) * weight_a + (b & 0x00ff00ffu) * weight_b) >> 8) & 0x00ff00ffu;
  const uint32_t green = (((a >> 8) & 0x00ff00ffu) * weight_a + ((b >> 8) & 0x00ff00ffu) * weight_b) & 0xff00ff00u;
  return red_blue | green;
}

[[gnu::always_inline]] inline uint32_t Texel(const LevelView& level, int x, int y) {
  uint32_t texel;
  std::memcpy(&texel, level.data + static_cast<size_t>(y) * level.step + static_cast<size_t>(x) * 4, 4);
  return texel;
}

// Samples normalised texture coordinates (1 = the whole image; kRepeat wraps, otherwise clamps),
// multiplies by shade (8.8 fixed point) and writes BGR.
template <bool kRepeat, bool kBilinear>
[[gnu::always_inline]] inline void SampleTexel(const LevelView& level, float u, float v, int shade, uint8_t* out) {
  const int w = level.width, h = level.height;
  int64_t fx_fixed = static_cast<int64_t>(u * static_cast<float>(w * 256)) - (kBilinear ? 128 : 0);
  int64_t fy_fixed = static_cast<int64_t>(v * static_cast<float>(h * 256)) - (kBilinear ? 128 : 0);
  if constexpr (kRepeat) {
    fx_fixed &= static_cast<int64_t>(w) * 256 - 1;
    fy_fixed &= static_cast<int64_t>(h) * 256 - 1;
  } else {
    fx_fixed = std::clamp<int64_t>(fx_fixed, 0, static_cast<int64_t>(w - 1) * 256);
    fy_fixed = std::clamp<int64_t>(fy_fixed, 0, static_cast<int64_t>(h - 1) * 256);
  }
  const int x0 = static_cast<int>(fx_fixed >> 8), y0 = static_cast<int>(fy_fixed >> 8);
  uint32_t texel;
  if constexpr (!kBilinear) {
    texel = Texel(level, x0, y0);
  } else {
    const uint32_t fx = static_cast<uint32_t>(fx_fixed & 255), fy = static_cast<uint32_t>(fy_fixed & 255);
    const int y1 = kRepeat ? (y0 + 1) & (h - 1) : std::min(y0 + 1, h - 1);
#if defined(__SSE2__)
    if (x0 + 1 < w) {
      // Both texels of a row in one 8-byte load; weights in 7 bits so products fit 16-bit lanes.
      const uint8_t* row0 = level.data + static_cast<size_t>(y0) * level.step + static_cast<size_t>(x0) * 4;
      const uint8_t* row1 = level.data + static_cast<size_t>(y1) * level.step + static_cast<size_t>(x0) * 4;
      const __m128i zero = _mm_setzero_si128();
      const __m128i top = _mm_unpacklo_epi8(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(row0)), zero);
      const __m128i bottom = _mm_unpacklo_epi8(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(row1)), zero);
      const int wx = static_cast<int>(fx >> 1), wy = static_cast<int>(fy >> 1);  // 0..127
      const short w00 = static_cast<short>((128 - wx) * (128 - wy)), w01 = static_cast<short>(wx * (128 - wy));
      const short w10 = static_cast<short>((128 - wx) * wy), w11 = static_cast<short>(wx * wy);
      // Pair each top texel channel with the one below it; madd sums the weighted pair per channel.
      const __m128i left = _mm_unpacklo_epi16(top, bottom);   // texel x0: (top, bottom) per channel
      const __m128i right = _mm_unpackhi_epi16(top, bottom);  // texel x0 + 1
      const __m128i sum = _mm_add_epi32(_mm_madd_epi16(left, _mm_setr_epi16(w00, w10, w00, w10, w00, w10, w00, w10)),
                                        _mm_madd_epi16(right, _mm_setr_epi16(w01, w11, w01, w11, w01, w11, w01, w11)));
      const __m128i channels = _mm_srli_epi32(sum, 14);
      const __m128i packed = _mm_packs_epi32(channels, channels);
      texel = static_cast<uint32_t>(_mm_cvtsi128_si32(_mm_packus_epi16(packed, packed)));
    } else {
      const int x1 = kRepeat ? (x0 + 1) & (w - 1) : std::min(x0 + 1, w - 1);
      texel = Lerp(Lerp(Texel(level, x0, y0), Texel(level, x1, y0), fx), Lerp(Texel(level, x0, y1), Texel(level, x1, y1), fx), fy);
    }
#else
    const int x1 = kRepeat ? (x0 + 1) & (w - 1) : std::min(x0 + 1, w - 1);
    texel = Lerp(Lerp(Texel(level, x0, y0), Texel(level, x1, y0), fx), Lerp(Texel(level, x0, y1), Texel(level, x1, y1), fx), fy);
#endif
  }
  out[0] = static_cast<uint8_t>(std::min<uint32_t>(255, ((texel & 0xff) * shade) >> 8));
  out[1] = static_cast<uint8_t>(std::min<uint32_t>(255, (((texel >> 8) & 0xff) * shade) >> 8));
  out[2] = static_cast<uint8_t>(std::min<uint32_t>(255, (((texel >> 16) & 0xff) * shade) >> 8));
}

template <bool kBilinear>
[[gnu::always_inline]] inline void Sample(const LevelView& level, float u, float v, bool repeat, int shade, uint8_t* out) {
  if (repeat) {
    SampleTexel<true, kBilinear>(level, u, v, shade, out);
  } else {
    SampleTexel<false, kBilinear>(level, u, v, shade, out);
  }
}

int ShadeFixed(double shade) { return static_cast<int>(std::clamp(shade * 256.0, 0.0, 65535.0)); }

// What the per-pixel intersection test reads of a panel, packed for the cache.
struct PanelTest {
  float k1, k2, k3, k4, k5;  // lambda = k1 / (k2 + k3 s), t = (k4 + k5 s) / (k2 + k3 s)
  float rise_low, rise_high; // bottom - cz and top - cz
  float min_distance;        // nearest horizontal distance to the camera
};

// Per-frame constants of one vertical panel; see the geometry note at the top.
struct PanelInView {
  float k1, k2, k3, k4, k5;
  float bottom, top;
  float u_per_t;             // texture u per unit of t
  float u_offset;            // texture u at t = 0
  float v_per_m;             // texture v per metre below the top
  float texels_u;            // |k5 k2 - k4 k3| * level-0 texels per unit t (horizontal footprint factor)
  float texels_v_per_m;      // level-0 texels per metre of height
  int texture;
  bool repeat;
  bool back;                 // the camera sees the plain back of a one-sided panel
  int shade;
  double s_low, s_high;      // azimuth interval it covers
  double min_distance;       // nearest horizontal distance to the camera
  bool full_height;          // floor to ceiling: hides everything behind it
  cv::Point2d start, extent; // from and (to - from) in camera (forward, left) coordinates
};

// Lower bound of the horizontal distance from the camera to the part of a panel that rays with
// azimuth tangents in [s0, s1] can hit.
double PanelDistanceInWedge(const PanelInView& panel, double s0, double s1) {
  const cv::Point2d a = panel.start, e = panel.extent;
  auto crossing = [&](double s) {  // where the ray (1, s) crosses the panel's line, as t
    const double den = e.y - s * e.x;
    return std::abs(den) < 1e-12 ? std::numeric_limits<double>::quiet_NaN() : (s * a.x - a.y) / den;
  };
  const double t0 = crossing(s0), t1 = crossing(s1);
  if (std::isnan(t0) || std::isnan(t1)) return panel.min_distance;
  const double low = std::clamp(std::min(t0, t1), 0.0, 1.0), high = std::clamp(std::max(t0, t1), 0.0, 1.0);
  const cv::Point2d p = a + e * low, q = a + e * high;
  if (p.x <= 0 || q.x <= 0) return panel.min_distance;  // the part behind the camera: no tighter bound
  return PointSegmentDistance({0, 0}, p, q);
}

struct SlabInView {
  float center_x, center_y, axis_x, axis_y;  // length axis (unit)
  float half_length, half_width, height;
  float u_per_m, v_per_m;                    // texture coordinates per metre along the axes
  float u_offset, v_offset;
  float texels_per_m;
  int texture;
  bool repeat;
  int shade;
  double s_low, s_high;
  double min_distance;
};

struct FrameSetup {
  double s_min, s_max, bin_scale;
  int bins;
};

// Azimuth interval [s_low, s_high] that a polygon (in camera-relative forward/left coordinates)
// covers after clipping it to the half-space in front of the camera; false when none of it is.
bool AzimuthInterval(const std::vector<cv::Point2d>& forward_left, bool closed, double* s_low, double* s_high) {
  std::vector<cv::Point2d> clipped;
  const size_t n = forward_left.size();
  const size_t edges = closed ? n : n - 1;
  auto keep = [&](cv::Point2d p) { clipped.push_back(p); };
  if (!closed && forward_left[0].x > kNearM) keep(forward_left[0]);
  for (size_t i = 0; i < edges; ++i) {
    const cv::Point2d p = forward_left[i], q = forward_left[(i + 1) % n];
    const bool p_in = p.x > kNearM, q_in = q.x > kNearM;
    if (p_in != q_in) {
      const double t = (kNearM - p.x) / (q.x - p.x);
      keep({kNearM, p.y + t * (q.y - p.y)});
    }
    if (q_in) keep(q);
  }
  if (clipped.empty()) return false;
  *s_low = std::numeric_limits<double>::infinity();
  *s_high = -std::numeric_limits<double>::infinity();
  for (const cv::Point2d& p : clipped) {
    const double s = p.y / std::max(p.x, kNearM);
    *s_low = std::min(*s_low, s);
    *s_high = std::max(*s_high, s);
  }
  return true;
}

// Candidate lists per azimuth bin (compressed rows): offsets has bins + 1 entries; the entries
// of a bin are sorted by the nearest distance the item can have within that bin, so a pixel's
// search can stop at the first entry farther than its best hit.
struct BinEntry {
  float distance;  // lower bound of the horizontal distance to the item within the bin, metres
  int item;
};

struct BinLists {
  std::vector<int> offsets;
  std::vector<BinEntry> entries;
};

template <typename Item, typename DistanceInBin>
BinLists BuildBins(const std::vector<Item>& items, const FrameSetup& setup, const std::vector<double>& occluder_distance,
                   DistanceInBin&& distance_in_bin) {
  BinLists lists;
  lists.offsets.assign(setup.bins + 1, 0);
  struct Pair {
    int bin;
    BinEntry entry;
  };
  std::vector<Pair> pairs;
  for (size_t i = 0; i < items.size(); ++i) {
    const Item& item = items[i];
    if (item.s_high < setup.s_min || item.s_low > setup.s_max) continue;
    const int first = std::clamp(static_cast<int>(std::floor((item.s_low - setup.s_min) * setup.bin_scale)), 0, setup.bins - 1);
    const int last = std::clamp(static_cast<int>(std::floor((item.s_high - setup.s_min) * setup.bin_scale)), 0, setup.bins - 1);
    for (int b = first; b <= last; ++b) {
      // Dropped when a floor-to-ceiling wall of the same bin hides it.
      const double distance = distance_in_bin(item, b);
      if (distance > occluder_distance[b]) continue;
      pairs.push_back({b, {static_cast<float>(distance), static_cast<int>(i)}});
      ++lists.offsets[b + 1];
    }
  }
  for (int b = 0; b < setup.bins; ++b) lists.offsets[b + 1] += lists.offsets[b];
  lists.entries.resize(pairs.size());
  std::vector<int> cursor(lists.offsets.begin(), lists.offsets.end() - 1);
  for (const Pair& pair : pairs) lists.entries[cursor[pair.bin]++] = pair.entry;
  for (int b = 0; b < setup.bins; ++b) {
    std::sort(lists.entries.begin() + lists.offsets[b], lists.entries.begin() + lists.offsets[b + 1],
              [](const BinEntry& x, const BinEntry& y) { return x.distance < y.distance; });
  }
  return lists;
}

}  // namespace

void RenderOptions::Check() const {
  OptionsCheck("RenderOptions")
      .InRange("width_px", width_px, 8, 8192)
      .InRange("height_px", height_px, 8, 8192)
      .InRange("focal_length_px", focal_length_px, 1, 1e5)
      .That(
          principal_x_px < 0 || principal_x_px <= width_px - 1, "principal_x_px",
          "must be negative (the centre) or in [0, width_px - 1], got " + FormatOptionNumber(principal_x_px))
      .That(
          principal_y_px < 0 || principal_y_px <= height_px - 1, "principal_y_px",
          "must be negative (the centre) or in [0, height_px - 1], got " + FormatOptionNumber(principal_y_px))
      .InRange("brightness", brightness, 0, 100);
}

bool ProjectPoint(const CameraPose& pose, const RenderOptions& options, cv::Point3d point, cv::Point2d* pixel) {
  const double cx = options.principal_x_px < 0 ? (options.width_px - 1) / 2.0 : options.principal_x_px;
  const double cy = options.principal_y_px < 0 ? (options.height_px - 1) / 2.0 : options.principal_y_px;
  const double cp = std::cos(pose.yaw_rad), sp = std::sin(pose.yaw_rad);
  const double ct = std::cos(pose.tilt_rad), st = std::sin(pose.tilt_rad);
  const cv::Vec3d d(point.x - pose.position_m.x, point.y - pose.position_m.y, point.z - pose.position_m.z);
  const double forward = d.dot(cv::Vec3d(ct * cp, ct * sp, st));
  const double left = d.dot(cv::Vec3d(-sp, cp, 0));
  const double up = d.dot(cv::Vec3d(-st * cp, -st * sp, ct));
  if (forward <= 0) return false;
  *pixel = {cx - options.focal_length_px * left / forward, cy - options.focal_length_px * up / forward};
  return true;
}

double DistanceAlongRay(const World& world, cv::Point3d origin, cv::Vec3d direction) {
  const double length = cv::norm(direction);
  if (!(length > 0)) throw std::invalid_argument("DistanceAlongRay: zero direction");
  const cv::Vec3d d = direction / length;
  const cv::Point2d o(origin.x, origin.y), r(d[0], d[1]);
  double best = std::numeric_limits<double>::infinity();
  if (d[2] < 0) best = std::min(best, -origin.z / d[2]);
  if (d[2] > 0) best = std::min(best, (world.ceiling_height_m - origin.z) / d[2]);
  for (const Panel& panel : world.panels) {
    const cv::Point2d a = panel.from - o, e = panel.to - panel.from;
    const double den = Cross(r, e);
    if (std::abs(den) < 1e-12) continue;
    const double mu = Cross(a, e) / den, t = Cross(a, r) / den;
    const double z = origin.z + mu * d[2];
    if (mu > 0 && t >= 0 && t <= 1 && z >= panel.bottom_m && z <= panel.top_m) best = std::min(best, mu);
  }
  for (const Slab& slab : world.slabs) {
    if (d[2] == 0) continue;
    const double mu = (slab.height_m - origin.z) / d[2];
    if (!(mu > 0)) continue;
    const cv::Point2d p = o + r * mu - slab.center;
    const cv::Point2d axis(std::cos(slab.yaw_rad), std::sin(slab.yaw_rad));
    if (std::abs(p.dot(axis)) <= slab.half_length_m && std::abs(Cross(axis, p)) <= slab.half_width_m) {
      best = std::min(best, mu);
    }
  }
  return best;
}

cv::Mat RenderView(const World& world, const CameraPose& pose, const RenderOptions& options) {
  options.Check();
  const int width = options.width_px, height = options.height_px;
  const double f = options.focal_length_px;
  const double cx = options.principal_x_px < 0 ? (width - 1) / 2.0 : options.principal_x_px;
  const double cy = options.principal_y_px < 0 ? (height - 1) / 2.0 : options.principal_y_px;
  if (cx < 0 || cx > width - 1 || cy < 0 || cy > height - 1) throw std::invalid_argument("principal point outside the image");
  const double ct = std::cos(pose.tilt_rad), st = std::sin(pose.tilt_rad);
  auto row_a = [&](double v) { return f * ct + (v - cy) * st; };
  auto row_c = [&](double v) { return f * st - (v - cy) * ct; };
  const double a_min = std::min(row_a(0), row_a(height - 1));
  if (a_min < 0.05 * f) {
    throw std::invalid_argument("camera tilt " + std::to_string(pose.tilt_rad) +
                                " rad makes part of the view look straight up or down");
  }
  const std::vector<TextureView> textures = ViewTextures(world);
  auto texture_view = [&](const TextureMapping& look, const std::string& what) -> const TextureView& {
    if (look.texture < 0 || look.texture >= static_cast<int>(textures.size())) {
      throw std::invalid_argument(what + ": texture index " + std::to_string(look.texture) + " out of range");
    }
    return textures[look.texture];
  };

  const cv::Point2d camera(pose.position_m.x, pose.position_m.y);
  const double cz = pose.position_m.z;
  const cv::Point2d forward(std::cos(pose.yaw_rad), std::sin(pose.yaw_rad));
  const cv::Point2d left(-forward.y, forward.x);
  const Lighting& light = options.lighting ? *options.lighting : world.lighting;
  const cv::Point2d light_horizontal = cv::Point2d(std::cos(light.key_azimuth_rad), std::sin(light.key_azimuth_rad)) *
                                       std::cos(light.key_elevation_rad);
  const double light_up = std::sin(light.key_elevation_rad);

  FrameSetup setup;
  setup.s_max = cx / a_min + 1e-6;
  setup.s_min = -(width - 1 - cx) / a_min - 1e-6;
  setup.bins = std::clamp(width * 2, 64, 8192);
  setup.bin_scale = setup.bins / (setup.s_max - setup.s_min);
  auto bin_edge = [&](int b) { return setup.s_min + b / setup.bin_scale; };

  auto to_camera = [&](cv::Point2d p) {
    const cv::Point2d d = p - camera;
    return cv::Point2d(d.dot(forward), d.dot(left));
  };

  // Panels seen this frame.
  std::vector<PanelInView> panels;
  panels.reserve(world.panels.size());
  for (const Panel& panel : world.panels) {
    const cv::Point2d a = panel.from - camera, e = panel.to - panel.from;
    double k1 = Cross(a, e);
    const double length = std::sqrt(e.dot(e));
    if (std::abs(k1) < 1e-9 || length < 1e-9 || panel.top_m <= panel.bottom_m) continue;
    PanelInView view{};
    if (!AzimuthInterval({to_camera(panel.from), to_camera(panel.to)}, false, &view.s_low, &view.s_high)) continue;
    const bool front = k1 < 0;  // camera on the right of from -> to
    if (!front && panel.back == PanelBack::kCulled) continue;
    const double sign = k1 > 0 ? 1.0 : -1.0;
    double k2 = Cross(forward, e), k3 = Cross(left, e), k4 = Cross(a, forward), k5 = Cross(a, left);
    k1 *= sign, k2 *= sign, k3 *= sign, k4 *= sign, k5 *= sign;
    const TextureView& tex = texture_view(panel.look, "panel of " + panel.owner);
    view.k1 = static_cast<float>(k1), view.k2 = static_cast<float>(k2), view.k3 = static_cast<float>(k3);
    view.k4 = static_cast<float>(k4), view.k5 = static_cast<float>(k5);
    view.bottom = static_cast<float>(panel.bottom_m), view.top = static_cast<float>(panel.top_m);
    view.repeat = panel.look.repeat;
    view.u_per_t = static_cast<float>(panel.look.repeat ? length / panel.look.tile_width_m : 1.0);
    view.u_offset = static_cast<float>(panel.look.repeat ? panel.look.u_offset : 0.0);
    view.v_per_m = static_cast<float>(panel.look.repeat ? 1.0 / panel.look.tile_height_m : 1.0 / (panel.top_m - panel.bottom_m));
    view.texels_u = static_cast<float>(std::abs(k5 * k2 - k4 * k3) * view.u_per_t * tex.width0);
    view.texels_v_per_m = view.v_per_m * tex.height0;
    view.texture = panel.look.texture;
    view.back = !front && panel.back == PanelBack::kPlain;
    const cv::Point2d right_normal = cv::Point2d(e.y, -e.x) / length;
    const cv::Point2d normal = front ? right_normal : -right_normal;
    const double lit = light.ambient + light.key * std::max(0.0, normal.dot(light_horizontal));
    view.shade = ShadeFixed((view.back ? 0.45 : panel.look.shade) * lit * options.brightness);
    view.min_distance = PointSegmentDistance(camera, panel.from, panel.to);
    view.full_height = panel.bottom_m <= 1e-6 && panel.top_m >= world.ceiling_height_m - 1e-6;
    view.start = to_camera(panel.from);
    view.extent = to_camera(panel.to) - view.start;
    panels.push_back(view);
  }

  // Slabs seen this frame.
  std::vector<SlabInView> slabs;
  for (const Slab& slab : world.slabs) {
    const cv::Point2d axis(std::cos(slab.yaw_rad), std::sin(slab.yaw_rad)), across(-axis.y, axis.x);
    const cv::Point2d corners[4] = {slab.center + axis * slab.half_length_m + across * slab.half_width_m,
                                    slab.center - axis * slab.half_length_m + across * slab.half_width_m,
                                    slab.center - axis * slab.half_length_m - across * slab.half_width_m,
                                    slab.center + axis * slab.half_length_m - across * slab.half_width_m};
    SlabInView view{};
    std::vector<cv::Point2d> local;
    for (const cv::Point2d& corner : corners) local.push_back(to_camera(corner));
    if (!AzimuthInterval(local, true, &view.s_low, &view.s_high)) continue;
    const TextureView& tex = texture_view(slab.look, "slab of " + slab.owner);
    view.center_x = static_cast<float>(slab.center.x), view.center_y = static_cast<float>(slab.center.y);
    view.axis_x = static_cast<float>(axis.x), view.axis_y = static_cast<float>(axis.y);
    view.half_length = static_cast<float>(slab.half_length_m), view.half_width = static_cast<float>(slab.half_width_m);
    view.height = static_cast<float>(slab.height_m);
    view.repeat = slab.look.repeat;
    if (slab.look.repeat) {
      view.u_per_m = static_cast<float>(1.0 / slab.look.tile_width_m);
      view.v_per_m = static_cast<float>(1.0 / slab.look.tile_height_m);
      view.u_offset = view.v_offset = 0;
    } else {
      // The image lies on the slab with its top edge along +across, as a page on a desk.
      view.u_per_m = static_cast<float>(1.0 / (2 * slab.half_length_m));
      view.v_per_m = static_cast<float>(-1.0 / (2 * slab.half_width_m));
      view.u_offset = view.v_offset = 0.5f;
    }
    view.texels_per_m = std::max(view.u_per_m * tex.width0, std::abs(view.v_per_m) * tex.height0);
    view.texture = slab.look.texture;
    const bool from_above = cz > slab.height_m;
    view.shade = ShadeFixed(slab.look.shade * (light.ambient + (from_above ? light.key * light_up : 0.0)) * options.brightness);
    // Nearest horizontal distance: zero when the camera is over the slab.
    const cv::Point2d rel = camera - slab.center;
    const double along = std::max(0.0, std::abs(rel.dot(axis)) - slab.half_length_m);
    const double side = std::max(0.0, std::abs(Cross(axis, rel)) - slab.half_width_m);
    view.min_distance = std::hypot(along, side);
    slabs.push_back(view);
  }

  // Per bin, the farthest point of the nearest floor-to-ceiling panel that covers the whole bin:
  // nothing whose nearest point is farther can be seen in that bin.
  std::vector<double> occluder(setup.bins, std::numeric_limits<double>::infinity());
  for (const PanelInView& panel : panels) {
    if (!panel.full_height) continue;
    const int first = std::max(0, static_cast<int>(std::ceil((panel.s_low - setup.s_min) * setup.bin_scale)));
    const int last = std::min(setup.bins - 1, static_cast<int>(std::floor((panel.s_high - setup.s_min) * setup.bin_scale)) - 1);
    for (int b = first; b <= last; ++b) {
      double farthest = 0;
      for (double s : {bin_edge(b), bin_edge(b + 1)}) {
        const double den = panel.k2 + panel.k3 * s;
        if (den <= 0) {
          farthest = std::numeric_limits<double>::infinity();
          break;
        }
        farthest = std::max(farthest, panel.k1 / den * std::sqrt(1 + s * s));
      }
      occluder[b] = std::min(occluder[b], farthest * (1 + 1e-4) + 1e-4);
    }
  }
  const BinLists panel_bins = BuildBins(panels, setup, occluder, [&](const PanelInView& panel, int b) {
    // Widened by a little so that float rounding of a pixel's bin can never break the bound.
    const double margin = 0.02 / setup.bin_scale;
    return PanelDistanceInWedge(panel, bin_edge(b) - margin, bin_edge(b + 1) + margin);
  });
  std::vector<PanelTest> tests;
  tests.reserve(panels.size());
  for (const PanelInView& p : panels) {
    tests.push_back({p.k1, p.k2, p.k3, p.k4, p.k5, static_cast<float>(p.bottom - cz), static_cast<float>(p.top - cz),
                     static_cast<float>(p.min_distance)});
  }
  const BinLists slab_bins = BuildBins(slabs, setup, occluder, [](const SlabInView& slab, int) { return slab.min_distance; });

  const TextureView& floor_tex = texture_view(world.floor, "floor");
  const TextureView& ceiling_tex = texture_view(world.ceiling, "ceiling");
  const int floor_shade = ShadeFixed(world.floor.shade * (light.ambient + light.key * light_up) * options.brightness);
  // The ceiling is lit by light bounced off the floor and walls: ambient plus half the key.
  const int ceiling_shade = ShadeFixed(world.ceiling.shade * (light.ambient + 0.5 * light.key) * options.brightness);
  const float cam_x = static_cast<float>(camera.x), cam_y = static_cast<float>(camera.y), cam_z = static_cast<float>(cz);
  const float fwd_x = static_cast<float>(forward.x), fwd_y = static_cast<float>(forward.y);
  const float left_x = static_cast<float>(left.x), left_y = static_cast<float>(left.y);
  const float s_min = static_cast<float>(setup.s_min), bin_scale = static_cast<float>(setup.bin_scale);
  const bool bilinear = options.bilinear;

  cv::Mat image(height, width, CV_8UC3);
  for (int v = 0; v < height; ++v) {
    const double a = row_a(v), c = row_c(v);
    const double k = c / a;  // height gained per unit of lambda
    const float kf = static_cast<float>(k), inv_a = static_cast<float>(1.0 / a);
    uint8_t* out = image.ptr<uint8_t>(v);

    // Floor (looking down) or ceiling (looking up): lambda is the same for the whole row.
    const bool sees_floor = k < 0;
    const TextureMapping& plane_look = sees_floor ? world.floor : world.ceiling;
    const TextureView& plane_tex = sees_floor ? floor_tex : ceiling_tex;
    const double plane_z = sees_floor ? 0.0 : world.ceiling_height_m;
    double plane_lambda = k != 0 ? (plane_z - cz) / k : std::numeric_limits<double>::infinity();
    if (!(plane_lambda > 0)) plane_lambda = std::numeric_limits<double>::infinity();
    const bool plane_finite = std::isfinite(plane_lambda);
    float plane_u0 = 0, plane_us = 0, plane_v0 = 0, plane_vs = 0;
    int plane_level = 0;
    if (plane_finite) {
      // The floor point C + lambda (F0 + s L) in tile units, linear in s.
      const double tu = 1.0 / plane_look.tile_width_m, tv = 1.0 / plane_look.tile_height_m;
      plane_u0 = static_cast<float>((camera.x + plane_lambda * forward.x) * tu);
      plane_us = static_cast<float>(plane_lambda * left.x * tu);
      plane_v0 = static_cast<float>(-(camera.y + plane_lambda * forward.y) * tv);
      plane_vs = static_cast<float>(-plane_lambda * left.y * tv);
      // Footprint of a pixel on the plane: across (lambda / a) and along (d lambda / dv).
      const double along = std::abs((plane_z - cz) * f / (a * a * k * k));
      const double texels_per_m = std::max(plane_tex.width0 * tu, plane_tex.height0 * tv);
      plane_level = MipLevel(static_cast<float>(std::max(plane_lambda / a, along) * texels_per_m),
                             static_cast<int>(plane_tex.levels.size()));
    }
    const float plane_lambda_f = static_cast<float>(plane_lambda);
    const int plane_shade = sees_floor ? floor_shade : ceiling_shade;
    const float vertical_footprint = static_cast<float>(f / (a * a));  // metres of height per pixel per lambda

    auto render_row = [&]<bool kBilinear>() {
    for (int u = 0; u < width; ++u, out += 3) {
      const float s = static_cast<float>(cx - u) * inv_a;
      const int bin = std::clamp(static_cast<int>((s - s_min) * bin_scale), 0, setup.bins - 1);
      float best = plane_lambda_f;
      int hit_panel = -1, hit_slab = -1;
      float hit_t = 0, hit_z = 0, hit_inv = 0;
      // Division-free tests (den > 0): lambda = k1 / den < best, 0 <= t <= 1 and
      // bottom <= cz + k lambda <= top, all multiplied through by den.
      int hit_den_item = -1;
      float hit_den = 1, hit_t_den = 0;
      const float ray_length = std::sqrt(1 + s * s);  // horizontal metres per unit of lambda
      float best_m = best * ray_length;
      for (int i = panel_bins.offsets[bin]; i < panel_bins.offsets[bin + 1]; ++i) {
        const BinEntry& entry = panel_bins.entries[i];
        if (entry.distance > best_m) break;  // sorted: all the rest are farther
        const int item = entry.item;
        const PanelTest& p = tests[item];
        const float den = p.k2 + p.k3 * s;
        if (!(den > 0) || p.k1 >= best * den) continue;
        const float t_den = p.k4 + p.k5 * s;
        if (t_den < 0 || t_den > den) continue;
        const float rise = kf * p.k1;  // (z - cz) * den
        if (rise < p.rise_low * den || rise > p.rise_high * den) continue;
        best = p.k1 / den, best_m = best * ray_length, hit_den_item = item, hit_den = den, hit_t_den = t_den;
      }
      if (hit_den_item >= 0) {
        hit_panel = hit_den_item;
        hit_inv = 1.0f / hit_den;
        hit_t = hit_t_den * hit_inv;
        hit_z = cam_z + kf * best;
      }
      if (kf != 0) {
        for (int i = slab_bins.offsets[bin]; i < slab_bins.offsets[bin + 1]; ++i) {
          const BinEntry& entry = slab_bins.entries[i];
          if (entry.distance > best * ray_length) break;
          const SlabInView& q = slabs[entry.item];
          const float lambda = (q.height - cam_z) / kf;
          if (!(lambda > 0) || lambda >= best) continue;
          const float dx = cam_x + lambda * (fwd_x + s * left_x) - q.center_x;
          const float dy = cam_y + lambda * (fwd_y + s * left_y) - q.center_y;
          const float along = dx * q.axis_x + dy * q.axis_y, across = dy * q.axis_x - dx * q.axis_y;
          if (std::abs(along) > q.half_length || std::abs(across) > q.half_width) continue;
          best = lambda, hit_slab = entry.item, hit_panel = -1, hit_t = along, hit_z = across;
        }
      }
      if (hit_slab >= 0) {
        const SlabInView& q = slabs[hit_slab];
        const TextureView& tex = textures[q.texture];
        const float footprint = best * inv_a * q.texels_per_m;
        const int level = MipLevel(footprint, static_cast<int>(tex.levels.size()));
        Sample<kBilinear>(tex.levels[level], hit_t * q.u_per_m + q.u_offset, hit_z * q.v_per_m + q.v_offset, q.repeat,
                          q.shade, out);
      } else if (hit_panel >= 0) {
        const PanelInView& p = panels[hit_panel];
        if (p.back) {
          const uint8_t grey = static_cast<uint8_t>(std::min(255, (128 * p.shade) >> 8));
          out[0] = out[1] = out[2] = grey;
          continue;
        }
        const TextureView& tex = textures[p.texture];
        const float footprint = std::max(p.texels_u * hit_inv * hit_inv * inv_a,
                                         best * vertical_footprint * p.texels_v_per_m);
        const int level = MipLevel(footprint, static_cast<int>(tex.levels.size()));
        Sample<kBilinear>(tex.levels[level], hit_t * p.u_per_t + p.u_offset, (p.top - hit_z) * p.v_per_m, p.repeat, p.shade,
                          out);
      } else if (plane_finite) {
        SampleTexel<true, kBilinear>(plane_tex.levels[plane_level], plane_u0 + plane_us * s, plane_v0 + plane_vs * s,
                                     plane_shade, out);
      } else {
        out[0] = out[1] = out[2] = 0;
      }
    }
    };
    if (bilinear) {
      render_row.template operator()<true>();
    } else {
      render_row.template operator()<false>();
    }
  }
  return image;
}

}  // namespace robotd::drivers::sim
