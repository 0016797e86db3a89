#pragma once
// The simulated world: a floor plan of vertical textured rectangles (walls, posters, box sides,
// desk edges and legs) and horizontal ones (desk tops, box lids) between one floor and one
// ceiling, with lighting and named spots. Plain data, immutable once loaded, shared by the
// renderer and the simulated drivers. Coordinates: metres, x east, y north, z up from the floor.
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "drivers/base.h"
#include "drivers/sim/texture.h"

namespace robotd::drivers::sim {

// How a texture covers a surface.
struct TextureMapping {
  int texture = 0;           // index into World::textures
  bool repeat = true;        // true: one copy every tile_*_m (walls, floors); false: stretched once over the surface
  double tile_width_m = 1;   // size of one copy of the image on the surface (repeat only)
  double tile_height_m = 1;
  double shade = 1;          // surface reflectance factor (1 = as photographed)
  double u_offset = 0;       // texture u (in tiles) at the start of the surface, so split walls stay continuous
};

// What the back of a panel shows.
enum class PanelBack {
  kTextured,  // the same texture (walls)
  kPlain,     // plain grey (the back of a free-standing poster)
  kCulled,    // nothing: the panel is a side of a closed solid, whose back is never seen from outside
};

// A vertical rectangle standing on the 2D segment from -> to, between bottom_m and top_m.
// Its front face is on the right of from -> to: a viewer facing the front sees `from` on the left.
struct Panel {
  cv::Point2d from, to;
  double bottom_m = 0, top_m = 2.5;
  TextureMapping look;
  PanelBack back = PanelBack::kTextured;
  bool obstacle = true;      // stops the base (walls, boxes, legs; not posters)
  std::string owner;         // the wall/poster/box it belongs to, for messages
};

// A horizontal rectangle at height_m: centre, half sizes along its own axes, yaw of its length axis.
struct Slab {
  cv::Point2d center;
  double yaw_rad = 0;
  double half_length_m = 0.5, half_width_m = 0.5;
  double height_m = 0.75;
  TextureMapping look;       // repeat: tiles in the slab's own frame; stretch: image over the slab
  std::string owner;
};

// A light from one direction plus ambient light. Brightness of a surface = shade * (ambient +
// key * max(0, cos(angle between its normal and the key light))).
struct Lighting {
  double ambient = 0.65;            // fraction of full brightness every surface gets
  double key = 0.45;                // directional part
  double key_azimuth_rad = 0.6;     // direction the light comes from, counter-clockwise from +x
  double key_elevation_rad = 0.9;   // above the horizon
};

struct Spot {
  std::string name;
  Pose2D pose;
};

struct World {
  std::string name;
  std::string source;                  // file it was loaded from ("" when built in code)
  double ceiling_height_m = 2.6;
  std::vector<Texture> textures;
  std::vector<Panel> panels;
  std::vector<Slab> slabs;
  TextureMapping floor;                // texture tiles in world x/y
  TextureMapping ceiling;
  Lighting lighting;
  std::vector<Spot> spots;
  std::string start_spot;              // where the robot starts unless configured otherwise

  const Spot* FindSpot(const std::string& name) const;
  // Adds a texture and returns its index.
  int AddTexture(Texture texture);
  std::optional<int> FindTexture(const std::string& name) const;
};

// Distance in the floor plane from `point` to the nearest obstacle panel whose vertical extent
// overlaps [0, height_m] (what a robot body of that height would touch); +inf when none.
double ClearanceM(const World& world, cv::Point2d point, double height_m);

// A world with one texture per kind of surface, for tests and examples: an empty rectangular room
// (width_m along x, depth_m along y, corner at the origin) with plaster walls, tiled floor.
World MakeEmptyRoom(double width_m, double depth_m, double height_m);

}  // namespace robotd::drivers::sim
