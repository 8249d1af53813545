// Writes a BuildingModel as a MuJoCo 2.2.2 world: `world.xml` plus its assets in one folder.
//
// What the folder holds: world.xml, wall.png and floor.png (seeded procedural textures with visual
// detail for visual odometry; wall.png tiles seamlessly and covers 1 m of wall), walls_visual_<i>.obj
// and floor_visual.obj (batched visual meshes, see MjcfOptions::visual_wall_meshes), sign_plate.obj
// (a plate whose front face carries the label texture; MuJoCo maps 2D textures onto box faces
// badly), one sign_<label>.png per label (TrueType text via worlds::RenderSignTexture), and
// mesh_<i>.obj for mesh obstacles.
//
// The world: <compiler angle="radian">, <statistic extent> pinned to 10 (the renderer's near/far
// planes are 0.01/zfar times the extent: 0.1 m near; far covers the building's diagonal), a
// headlight plus two directional lights, the visual meshes "walls_visual_<i>" (one per 16 m cell of
// the floor, non-colliding, group 0, first in the file) drawing the walls "wall_<i>", which are boxes
// for collision only (group 3: not drawn, but seen by contacts and by mj_ray with a null geomgroup;
// without visual_wall_meshes they are drawn themselves in group 0), the floor (a plane, or boxes
// around stairwell openings, drawn like the walls), the ceiling, stairs, crosswalk stripes
// (non-colliding), obstacles, and one body "sign_<label>" (or "sign_<label>_<k>" for repeats,
// "landmark_<text>" for landmarks, beside their door when the truth names one) per sign. Collision
// proxies of mesh furniture are in group 3 (not drawn). No cameras.
//
// Output is deterministic: the same building and options give byte-identical files.
#pragma once

#include <filesystem>
#include <string>

#include <opencv2/core.hpp>

#include "worlds/building.h"

namespace worlds {

struct MjcfOptions {
  std::string model_name = "wayfinder_world";
  unsigned texture_seed = 1;  // seeds the wall and floor textures
  bool ceiling = true;
  bool shadows = false;       // a shadow-casting light costs render speed
  int texture_px = 512;       // wall and floor texture size, [64, 2048]
  // Draw the walls as a few batched visual meshes (walls_visual.obj: per-face UVs in metres, the
  // texture repeating every metre) and keep the wall boxes for collision only, in group 3 (not
  // drawn; mj_ray with a null geomgroup and contacts still see them). False: one textured box per
  // wall, drawn and colliding (slower to render on llvmpipe).
  bool visual_wall_meshes = true;
  // Throws wf::InputError naming the field, e.g. `mjcf.texture_px = 8: must be in [64, 2048]`.
  void Validate() const;
};

struct MjcfSummary {
  std::filesystem::path world_xml;
  int geoms = 0;       // geoms in world.xml
  int wall_boxes = 0;
  int visual_meshes = 0;  // batched visual meshes (walls_visual_<i>, floor_visual); 0 without them
  int signs = 0;
};

// Creates `out_dir` if needed; writes the assets first and world.xml last (atomically), so a
// world.xml present means a complete world. Throws wf::InputError for bad options, an unwritable
// folder or a mesh obstacle assimp cannot read.
MjcfSummary WriteMjcfWorld(const BuildingModel& building, const std::filesystem::path& out_dir,
                           const MjcfOptions& options = {});

// The seeded textures (CV_8UC3), exposed for tests.
cv::Mat MakeWallTexture(int size_px, unsigned seed);
cv::Mat MakeFloorTexture(int size_px, unsigned seed);

}  // namespace worlds
