#include "drivers/sim/world_file.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <numbers>
#include <sstream>

#include "core/config_reader.h"
#include "core/units.h"
#include "drivers/sim/internal/toml_fields.h"

namespace robotd::drivers::sim {
namespace {

using internal::TomlFields;

constexpr double kMaxExtentM = 1e4;

uint64_t StableHash(const std::string& text) {
  uint64_t hash = 1469598103934665603ull;  // FNV-1a: the same seed on every platform
  for (unsigned char c : text) hash = (hash ^ c) * 1099511628211ull;
  return hash;
}

cv::Vec3b ReadColorBgr(TomlFields& fields, std::string_view key, cv::Vec3b fallback_bgr) {
  const std::vector<double> rgb = fields.Numbers(key, 3, 0, 255, {double(fallback_bgr[2]), double(fallback_bgr[1]), double(fallback_bgr[0])});
  return cv::Vec3b(cv::saturate_cast<uint8_t>(rgb[2]), cv::saturate_cast<uint8_t>(rgb[1]), cv::saturate_cast<uint8_t>(rgb[0]));
}

class WorldBuilder {
 public:
  WorldBuilder(TomlFields root, std::filesystem::path base_dir) : root_(std::move(root)), base_dir_(std::move(base_dir)) {}

  World Build(const std::string& source_name) {
    world_.source = source_name;
    world_.name = root_.String("name", std::filesystem::path(source_name).stem().string());
    world_.ceiling_height_m = root_.Number("ceiling_height_m", 2.6, 0.5, 50);
    ReadLighting();
    ReadTextures();
    world_.floor = ReadPlane("floor", {1.0, 1.0}, 0.85);
    world_.ceiling = ReadPlane("ceiling", {1.2, 1.2}, 0.95);
    for (TomlFields& wall : root_.Tables("walls")) ReadWall(wall);
    for (TomlFields& poster : root_.Tables("posters")) ReadPoster(poster);
    for (TomlFields& box : root_.Tables("boxes")) ReadBox(box);
    for (TomlFields& desk : root_.Tables("desks")) ReadDesk(desk);
    for (TomlFields& spot : root_.Tables("spots")) ReadSpot(spot);
    world_.start_spot = root_.String("start_spot", world_.spots.empty() ? "" : world_.spots.front().name);
    if (!world_.start_spot.empty() && world_.FindSpot(world_.start_spot) == nullptr) {
      root_.Fail("start_spot", "no spot named \"" + world_.start_spot + "\"");
    }
    root_.RejectUnknownKeys();
    return std::move(world_);
  }

 private:
  void ReadLighting() {
    std::optional<TomlFields> lighting = root_.Table("lighting");
    if (!lighting) return;
    Lighting& light = world_.lighting;
    light.ambient = lighting->Number("ambient", light.ambient, 0, 4);
    light.key = lighting->Number("key", light.key, 0, 4);
    light.key_azimuth_rad =
        lighting->Number("key_azimuth_deg", light.key_azimuth_rad / kDegree, -360, 360) * kDegree;
    light.key_elevation_rad =
        lighting->Number("key_elevation_deg", light.key_elevation_rad / kDegree, 0, 90) * kDegree;
    lighting->RejectUnknownKeys();
  }

  void ReadTextures() {
    std::optional<TomlFields> textures = root_.Table("textures");
    if (!textures) return;
    // Each texture costs up to ~6 MB (1024 px side and its mip pyramid): a short file must not
    // be able to ask for gigabytes (the shipped worlds have at most 43).
    constexpr size_t kMaxTextures = 256;
    const std::vector<std::string> names = textures->Keys();
    if (names.size() > kMaxTextures) {
      root_.Fail("textures", std::to_string(names.size()) + " textures, at most " + std::to_string(kMaxTextures));
    }
    for (const std::string& name : names) {
      std::optional<TomlFields> entry = textures->Table(name);
      ProceduralSpec spec;
      const std::string kind = entry->String("procedural", "blobs");
      try {
        spec.kind = ParseProceduralKind(kind);
      } catch (const std::invalid_argument& error) {
        entry->Fail("procedural", error.what());
      }
      spec.color_bgr = ReadColorBgr(*entry, "color", spec.color_bgr);
      spec.seed = static_cast<uint64_t>(entry->Integer("seed", static_cast<int64_t>(StableHash(name) >> 2), 0, INT64_MAX));
      spec.size_px = static_cast<int>(entry->Integer("size_px", spec.size_px, 8, 4096));
      const std::string file = entry->String("file", "");
      entry->RejectUnknownKeys();
      if (file.empty()) {
        world_.AddTexture(MakeTexture(name, std::string("procedural:") + kind, MakeProceduralImage(spec)));
      } else {
        const std::filesystem::path path = std::filesystem::path(file).is_absolute() ? std::filesystem::path(file) : base_dir_ / file;
        world_.AddTexture(LoadTextureOrFallback(name, path.string(), spec));
      }
    }
  }

  int TextureIndex(TomlFields& fields, std::string_view key, const std::string& fallback = "") {
    const std::string name = fallback.empty() ? fields.RequiredString(key) : fields.String(key, fallback);
    const std::optional<int> index = world_.FindTexture(name);
    if (!index) fields.Fail(key, "no texture named \"" + name + "\" in [textures]");
    return *index;
  }

  TextureMapping ReadPlane(std::string_view key, cv::Size2d tile, double shade) {
    std::optional<TomlFields> plane = root_.Table(key);
    if (!plane) {
      // No texture given: a plain procedural surface.
      const ProceduralSpec spec{key == "floor" ? ProceduralKind::kTiles : ProceduralKind::kPlaster,
                                key == "floor" ? cv::Vec3b(120, 130, 140) : cv::Vec3b(235, 235, 235), StableHash(std::string(key)), 256};
      const int index = world_.AddTexture(MakeTexture(std::string(key), "procedural", MakeProceduralImage(spec)));
      return {index, true, tile.width, tile.height, shade};
    }
    TextureMapping look;
    look.texture = TextureIndex(*plane, "texture");
    const cv::Size2d size = plane->SizeOrNumber("tile_m", tile, 0.01, 100);
    look.tile_width_m = size.width, look.tile_height_m = size.height;
    look.shade = plane->Number("shade", shade, 0, 4);
    plane->RejectUnknownKeys();
    return look;
  }

  void AddPanel(cv::Point2d from, cv::Point2d to, double bottom, double top, TextureMapping look, PanelBack back,
                bool obstacle, const std::string& owner) {
    if (top - bottom < 1e-6 || cv::norm(to - from) < 1e-6) return;
    world_.panels.push_back({from, to, bottom, top, look, back, obstacle, owner});
  }

  void ReadWall(TomlFields& wall) {
    const std::string owner = wall.String("name", wall.Path());
    std::vector<cv::Point2d> points = wall.RequiredPoints("points", 2);
    if (wall.Bool("closed", false)) points.push_back(points.front());
    const double bottom = wall.Number("bottom_m", 0, 0, kMaxExtentM);
    const double height = wall.Number("height_m", world_.ceiling_height_m - bottom, 0.01, kMaxExtentM);
    const double top = bottom + height;
    TextureMapping look;
    look.texture = TextureIndex(wall, "texture");
    const cv::Size2d tile = wall.SizeOrNumber("tile_m", {1.0, 1.0}, 0.01, 100);
    look.tile_width_m = tile.width, look.tile_height_m = tile.height;
    look.shade = wall.Number("shade", 1.0, 0, 4);
    struct Door {
      double from_m, to_m, height_m;
    };
    std::vector<Door> doors;
    for (TomlFields& door : wall.Tables("doors")) {
      const double at = door.RequiredNumber("at_m", 0, kMaxExtentM);
      const double width = door.Number("width_m", 0.9, 0.05, 100);
      const double door_height = door.Number("height_m", 2.05, 0.1, kMaxExtentM);
      door.RejectUnknownKeys();
      doors.push_back({at - width / 2, at + width / 2, bottom + door_height});
    }
    wall.RejectUnknownKeys();
    double arc = 0;
    for (size_t i = 0; i + 1 < points.size(); ++i) {
      const cv::Point2d a = points[i], b = points[i + 1];
      const double length = cv::norm(b - a);
      if (length < 1e-9) wall.Fail("points", "point " + std::to_string(i + 1) + " repeats the one before");
      // Cut the segment at door edges; pieces inside a door keep only the wall above the door.
      std::vector<double> cuts = {0.0, length};
      for (const Door& door : doors) {
        for (double edge : {door.from_m - arc, door.to_m - arc}) {
          if (edge > 0 && edge < length) cuts.push_back(edge);
        }
      }
      std::sort(cuts.begin(), cuts.end());
      for (size_t c = 0; c + 1 < cuts.size(); ++c) {
        const double s0 = cuts[c], s1 = cuts[c + 1];
        if (s1 - s0 < 1e-9) continue;
        const double middle = arc + (s0 + s1) / 2;
        double piece_bottom = bottom;
        for (const Door& door : doors) {
          if (middle > door.from_m && middle < door.to_m) piece_bottom = std::max(piece_bottom, door.height_m);
        }
        TextureMapping piece_look = look;
        piece_look.u_offset = (arc + s0) / look.tile_width_m;
        const cv::Point2d direction = (b - a) / length;
        AddPanel(a + direction * s0, a + direction * s1, piece_bottom, top, piece_look, PanelBack::kTextured, true, owner);
      }
      arc += length;
    }
  }

  // A poster's or a box's photograph: stretched once over the surface (not tiled), shaded.
  TextureMapping ReadPhoto(TomlFields& table) {
    TextureMapping look;
    look.texture = TextureIndex(table, "texture");
    look.repeat = false;
    look.shade = table.Number("shade", 1.0, 0, 4);
    return look;
  }

  void ReadPoster(TomlFields& poster) {
    const std::string owner = poster.String("name", poster.Path());
    TextureMapping look = ReadPhoto(poster);
    cv::Point2d from = poster.RequiredPoint("from"), to = poster.RequiredPoint("to");
    const double width = cv::norm(to - from);
    if (width < 1e-3) poster.Fail("to", "must differ from `from`");
    const double bottom = poster.Number("bottom_m", 1.0, -kMaxExtentM, kMaxExtentM);
    const double height = poster.Number("height_m", width / world_.textures[look.texture].aspect_ratio, 0.001, kMaxExtentM);
    // Lifted off the wall towards its front (the right of from -> to), so the wall cannot win
    // the depth test against it.
    const double offset = poster.Number("offset_m", 0.01, 0, 10);
    const bool two_sided = poster.Bool("two_sided", false);
    const bool obstacle = poster.Bool("obstacle", false);
    poster.RejectUnknownKeys();
    const cv::Point2d e = (to - from) / width;
    const cv::Point2d right(e.y, -e.x);
    from += right * offset, to += right * offset;
    AddPanel(from, to, bottom, bottom + height, look, two_sided ? PanelBack::kTextured : PanelBack::kPlain, obstacle, owner);
  }

  // Four outward-facing sides (front on the right when walking round counter-clockwise) and lid.
  void AddBox(cv::Point2d center, double yaw, double length, double width, double bottom, double height,
              const TextureMapping& sides, const TextureMapping& front, const TextureMapping& top, bool obstacle,
              const std::string& owner) {
    const cv::Point2d axis(std::cos(yaw), std::sin(yaw)), across(-axis.y, axis.x);
    const double hl = length / 2, hw = width / 2;
    const cv::Point2d corners[4] = {center - axis * hl - across * hw, center + axis * hl - across * hw,
                                    center + axis * hl + across * hw, center - axis * hl + across * hw};
    for (int i = 0; i < 4; ++i) {
      // Side 1 runs from (+hl, -hw) to (+hl, +hw): it faces +axis, the box's front.
      AddPanel(corners[i], corners[(i + 1) % 4], bottom, bottom + height, i == 1 ? front : sides, PanelBack::kCulled,
               obstacle, owner);
    }
    world_.slabs.push_back({center, yaw, hl, hw, bottom + height, top, owner});
    if (bottom > 0) world_.slabs.push_back({center, yaw, hl, hw, bottom, sides, owner});
  }

  void ReadBox(TomlFields& box) {
    const std::string owner = box.String("name", box.Path());
    TextureMapping sides = ReadPhoto(box);
    TextureMapping front = sides, top = sides;
    front.texture = TextureIndex(box, "front_texture", world_.textures[sides.texture].name);
    top.texture = TextureIndex(box, "top_texture", world_.textures[sides.texture].name);
    const cv::Point2d center = box.RequiredPoint("center");
    const std::vector<double> size = box.Numbers("size_m", 3, 0.005, kMaxExtentM, {});
    if (size.empty()) box.Fail("size_m", "is required ([length, width, height])");
    const double yaw = box.Number("yaw_deg", 0, -360, 360) * kDegree;
    const double bottom = box.Number("bottom_m", 0, 0, kMaxExtentM);
    const bool obstacle = box.Bool("obstacle", true);
    box.RejectUnknownKeys();
    AddBox(center, yaw, size[0], size[1], bottom, size[2], sides, front, top, obstacle, owner);
  }

  void ReadDesk(TomlFields& desk) {
    const std::string owner = desk.String("name", desk.Path());
    TextureMapping top;
    top.texture = TextureIndex(desk, "texture");
    const cv::Size2d tile = desk.SizeOrNumber("tile_m", {0.8, 0.8}, 0.01, 100);
    top.tile_width_m = tile.width, top.tile_height_m = tile.height;
    top.shade = desk.Number("shade", 1.0, 0, 4);
    TextureMapping legs = top;
    legs.texture = TextureIndex(desk, "leg_texture", world_.textures[top.texture].name);
    legs.tile_width_m = legs.tile_height_m = 0.5;
    const cv::Point2d center = desk.RequiredPoint("center");
    const std::vector<double> size = desk.Numbers("size_m", 2, 0.1, 100, {});
    if (size.empty()) desk.Fail("size_m", "is required ([length, width])");
    const double height = desk.Number("height_m", 0.75, 0.1, 10);
    const double thickness = desk.Number("thickness_m", 0.03, 0.005, 1);
    const double leg = desk.Number("leg_m", 0.05, 0.005, 1);
    const double yaw = desk.Number("yaw_deg", 0, -360, 360) * kDegree;
    desk.RejectUnknownKeys();
    if (thickness >= height) desk.Fail("thickness_m", "must be less than height_m");
    // The top as a thin box, then four legs inset from the corners.
    AddBox(center, yaw, size[0], size[1], height - thickness, thickness, top, top, top, true, owner);
    const cv::Point2d axis(std::cos(yaw), std::sin(yaw)), across(-axis.y, axis.x);
    const double inset_l = size[0] / 2 - leg / 2 - 0.03, inset_w = size[1] / 2 - leg / 2 - 0.03;
    for (int sx : {-1, 1}) {
      for (int sy : {-1, 1}) {
        AddBox(center + axis * (sx * inset_l) + across * (sy * inset_w), yaw, leg, leg, 0, height - thickness, legs,
               legs, legs, true, owner + " leg");
      }
    }
  }

  void ReadSpot(TomlFields& spot) {
    Spot result;
    result.name = spot.RequiredString("name");
    const cv::Point2d position = spot.RequiredPoint("position");
    result.pose = {position.x, position.y, spot.Number("yaw_deg", 0, -360, 360) * kDegree};
    if (world_.FindSpot(result.name) != nullptr) spot.Fail("name", "spot \"" + result.name + "\" defined twice");
    spot.RejectUnknownKeys();
    world_.spots.push_back(result);
  }

  TomlFields root_;
  std::filesystem::path base_dir_;
  World world_;
};

}  // namespace

World ParseWorld(std::string_view text, const std::string& source_name, const std::filesystem::path& base_dir) {
  toml::table table;
  try {
    table = toml::parse(text, source_name);
  } catch (const toml::parse_error& error) {
    const auto& begin = error.source().begin;
    throw ConfigError(source_name + ":" + std::to_string(begin.line) + ":" + std::to_string(begin.column) +
                      ": TOML syntax error: " + std::string(error.description()));
  }
  WorldBuilder builder(TomlFields(&table, "", std::make_shared<const std::string>(source_name)), base_dir);
  return builder.Build(source_name);
}

World LoadWorld(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw ConfigError(file.string() + ": cannot open world file");
  std::ostringstream text;
  text << in.rdbuf();
  return ParseWorld(text.str(), file.string(), file.parent_path());
}

}  // namespace robotd::drivers::sim
