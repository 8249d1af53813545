// The built world against the truth it came from: geometry by MuJoCo ray casts and collision
// checks, signs, determinism, extras (stairs, crosswalk, meshes), occupancy grid, mesh export, and
// the real CMU-Q corridor plan.
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "common/error.h"
#include "sim/mujoco_model.h"
#include "tests/support/test_support.h"
#include "tests/worlds/corridor_truth.h"
#include "tests/worlds/world_probe.h"
#include "worlds/building.h"
#include "worlds/mesh_export.h"
#include "worlds/mjcf_writer.h"
#include "worlds/occupancy_grid.h"
#include "worlds/sign_texture.h"

namespace {

using worlds::BuildingModel;

using wftest::CapsuleHits;
using wftest::InsideAnyWall;
using wftest::ReadFile;
using wftest::Ray;

struct Built {
  std::filesystem::path dir;
  worlds::MjcfSummary summary;
};

Built BuildCorridor(const std::string& name, const worlds::BuildingOptions& options = {}) {
  Built b;
  b.dir = wftest::FreshTempDir(name);
  b.summary = worlds::WriteMjcfWorld(BuildingModel::FromTruth(wftest::CorridorTruth(), options), b.dir);
  return b;
}

TEST(BuildingFromTruth, WallsAreMergedAndDoorsCut) {
  const BuildingModel b = BuildingModel::FromTruth(wftest::CorridorTruth());
  // 10 truth walls; each corridor wall loses three door gaps (4 pieces each), the rest stay whole.
  EXPECT_EQ(b.walls().size(), 4u + 4u + 8u);
  EXPECT_EQ(b.doors().size(), 6u);
  for (const auto& d : b.doors()) {
    EXPECT_NEAR(d.width_m, wftest::kDoorWidthM, 1e-9);
    EXPECT_GT((wftest::kCorridorY - d.centre_m.y()) * d.to_corridor.y(), 1.0) << d.room;
    EXPECT_NEAR(d.to_corridor.norm(), 1.0, 1e-9);
  }
  EXPECT_EQ(b.signs().size(), 7u);  // six doors and the EXIT landmark
}

TEST(BuildingFromTruth, SameInputGivesByteIdenticalWorld) {
  const Built a = BuildCorridor("det_a"), b = BuildCorridor("det_b");
  for (const auto& entry : std::filesystem::directory_iterator(a.dir)) {
    const auto other = b.dir / entry.path().filename();
    ASSERT_TRUE(std::filesystem::exists(other)) << other;
    EXPECT_EQ(ReadFile(entry.path()), ReadFile(other)) << entry.path().filename();
  }
  EXPECT_FALSE(ReadFile(a.dir / "world.xml").empty());
}

TEST(BuildingFromTruth, RaysFromTheCorridorCentreLineHitWallsWhereTheTruthSays) {
  const Built w = BuildCorridor("rays");
  sim::MjModelPtr m = sim::LoadModelFromFile(w.summary.world_xml);
  sim::MjDataPtr d = sim::MakeData(*m);
  mj_forward(m.get(), d.get());
  EXPECT_EQ(m->ncam, 0);
  const double face = 1.5 - wftest::kWallThicknessM / 2;  // centre line to wall face
  int checked = 0;
  for (double x = 0.3; x <= 11.7; x += 0.1) {
    bool at_door = false;
    for (double dx : wftest::kDoorX) at_door |= std::abs(x - dx) < wftest::kDoorWidthM / 2 + 0.02;
    const Eigen::Vector3d p(x, wftest::kCorridorY, 1.0);
    if (at_door) {
      // Through the door to the room's back wall (outer walls at y = 0 and 11).
      EXPECT_NEAR(Ray(*m, *d, p, {0, 1, 0}), 5.5 - wftest::kWallThicknessM / 2, 0.02) << x;
      EXPECT_NEAR(Ray(*m, *d, p, {0, -1, 0}), 5.5 - wftest::kWallThicknessM / 2, 0.02) << x;
    } else {
      EXPECT_NEAR(Ray(*m, *d, p, {0, 1, 0}), face, 0.02) << x;
      EXPECT_NEAR(Ray(*m, *d, p, {0, -1, 0}), face, 0.02) << x;
    }
    ++checked;
  }
  EXPECT_GT(checked, 100);
  // Along the corridor to the end walls.
  EXPECT_NEAR(Ray(*m, *d, {1.0, 5.5, 1.0}, {1, 0, 0}), 11.0 - wftest::kWallThicknessM / 2, 0.02);
  EXPECT_NEAR(Ray(*m, *d, {1.0, 5.5, 1.0}, {-1, 0, 0}), 1.0 - wftest::kWallThicknessM / 2, 0.02);
  // Down to the floor, up to the ceiling.
  EXPECT_NEAR(Ray(*m, *d, {1.0, 5.5, 1.0}, {0, 0, -1}), 1.0, 0.02);
  EXPECT_NEAR(Ray(*m, *d, {1.0, 5.5, 1.0}, {0, 0, 1}), 1.7, 0.02);
}

TEST(BuildingFromTruth, WallsAreDrawnByBatchedMeshesAndCollideAsBoxes) {
  const Built w = BuildCorridor("batched");
  sim::MjModelPtr m = sim::LoadModelFromFile(w.summary.world_xml);
  sim::MjDataPtr d = sim::MakeData(*m);
  mj_forward(m.get(), d.get());
  int boxes = 0, meshes = 0;
  for (int g = 0; g < m->ngeom; ++g) {
    const std::string name = mj_id2name(m.get(), mjOBJ_GEOM, g);
    if (name.rfind("wall_", 0) == 0) {
      ++boxes;
      EXPECT_EQ(m->geom_group[g], 3) << name;  // not drawn
      EXPECT_NE(m->geom_contype[g], 0) << name;
    } else if (name.rfind("walls_visual_", 0) == 0) {
      ++meshes;
      EXPECT_EQ(m->geom_group[g], 0) << name;
      EXPECT_EQ(m->geom_contype[g] | m->geom_conaffinity[g], 0) << name;
      EXPECT_EQ(m->tex_type[m->mat_texid[m->geom_matid[g]]], mjTEXTURE_2D) << name;
    }
  }
  EXPECT_EQ(boxes, 16);
  EXPECT_EQ(meshes, 1);
  EXPECT_EQ(w.summary.wall_boxes, 16);
  // UVs are metric: the 12 m walls' faces span 12 texture repeats (u = +-x on faces along x).
  const std::string obj = ReadFile(w.dir / "walls_visual_0.obj");
  double u_min = 1e9, u_max = -1e9;
  std::istringstream in(obj);
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("vt ", 0) != 0) continue;
    const double u = std::stod(line.substr(3));
    u_min = std::min(u_min, u), u_max = std::max(u_max, u);
  }
  EXPECT_NEAR(u_max, 12.0 + wftest::kWallThicknessM / 2, 1e-3);
  EXPECT_NEAR(u_min, -(12.0 + wftest::kWallThicknessM / 2), 1e-3);
  // Cameras (groups 0-2) and collision (all groups) see the wall at the same place.
  const Eigen::Vector3d p(3.0, 5.5, 1.0);
  EXPECT_NEAR(Ray(*m, *d, p, {0, 1, 0}, wftest::kVisibleGroups), 1.5 - wftest::kWallThicknessM / 2, 1e-4);
  const mjtByte collision_only[mjNGROUP] = {0, 0, 0, 1, 0, 0};
  EXPECT_NEAR(Ray(*m, *d, p, {0, 1, 0}, collision_only), 1.5 - wftest::kWallThicknessM / 2, 1e-4);
  // Without batching, every wall box is drawn itself.
  const auto dir = wftest::FreshTempDir("unbatched");
  worlds::MjcfOptions o;
  o.visual_wall_meshes = false;
  const worlds::MjcfSummary plain = worlds::WriteMjcfWorld(BuildingModel::FromTruth(wftest::CorridorTruth()), dir, o);
  EXPECT_EQ(plain.visual_meshes, 0);
  sim::MjModelPtr mp = sim::LoadModelFromFile(plain.world_xml);
  EXPECT_EQ(mp->geom_group[sim::RequireId(*mp, mjOBJ_GEOM, "wall_0")], 0);
}

TEST(BuildingFromTruth, NoCorridorPointLiesInsideAWall) {
  const Built w = BuildCorridor("inside");
  sim::MjModelPtr m = sim::LoadModelFromFile(w.summary.world_xml);
  sim::MjDataPtr d = sim::MakeData(*m);
  mj_forward(m.get(), d.get());
  const worlds::PlanTruth t = wftest::CorridorTruth();
  for (const auto& n : t.graph_nodes) {
    const Eigen::Vector2d p = t.PixelToWorld(n.px);
    for (double z : {0.1, 1.0, 2.0}) EXPECT_FALSE(InsideAnyWall(*m, *d, {p.x(), p.y(), z})) << p.transpose();
  }
  // The check can fail: a point on a wall's centre line is inside.
  EXPECT_TRUE(InsideAnyWall(*m, *d, {1.0, 4.0, 1.0}));
}

TEST(BuildingFromTruth, EveryDoorAdmitsAQuarterMetreCapsule) {
  const Built w = BuildCorridor("capsule");
  for (double x : wftest::kDoorX) {
    EXPECT_EQ(CapsuleHits(w.summary.world_xml, {x, 5.5}, {x, 9.0}), 0) << "north door at x = " << x;
    EXPECT_EQ(CapsuleHits(w.summary.world_xml, {x, 5.5}, {x, 2.0}), 0) << "south door at x = " << x;
  }
  // Beside a door the same sweep is blocked by the wall.
  EXPECT_GT(CapsuleHits(w.summary.world_xml, {3.0, 5.5}, {3.0, 9.0}), 10);
}

TEST(BuildingFromTruth, EachDoorHasASignBodyWithItsLabelTexture) {
  const Built w = BuildCorridor("signs");
  sim::MjModelPtr m = sim::LoadModelFromFile(w.summary.world_xml);
  sim::MjDataPtr d = sim::MakeData(*m);
  mj_forward(m.get(), d.get());
  const worlds::PlanTruth t = wftest::CorridorTruth();
  for (const auto& door : t.doors) {
    const int body = sim::RequireId(*m, mjOBJ_BODY, "sign_" + door.room);
    const int geom = m->body_geomadr[body];
    ASSERT_GE(geom, 0);
    const int mat = m->geom_matid[geom];
    ASSERT_GE(mat, 0);
    EXPECT_STREQ(mj_id2name(m.get(), mjOBJ_MATERIAL, mat), ("sign_" + door.room).c_str());
    // The texture file is the TrueType rendering of the label.
    const cv::Mat tex = cv::imread((w.dir / ("sign_" + door.room + ".png")).string(), cv::IMREAD_COLOR);
    const cv::Mat expected = worlds::RenderSignTexture(door.room);
    ASSERT_EQ(tex.size(), expected.size());
    EXPECT_EQ(cv::norm(tex, expected, cv::NORM_INF), 0.0) << door.room;
    // Beside the door, at 1.5 m, on the corridor face of the wall, facing the corridor.
    const Eigen::Vector3d p(d->xpos + 3 * body);
    const double door_x = t.PixelToWorld((door.hinge_px + door.latch_px) / 2).x();
    EXPECT_NEAR(p.z(), 1.5, 1e-9);
    EXPECT_GT(std::abs(p.x() - door_x), wftest::kDoorWidthM / 2 + 0.15);
    EXPECT_LT(std::abs(p.x() - door_x), 1.0);
    EXPECT_NEAR(std::abs(p.y() - wftest::kCorridorY), 1.5 - wftest::kWallThicknessM / 2 - 0.006, 1e-3);
  }
  sim::RequireId(*m, mjOBJ_BODY, "landmark_EXIT");
}

TEST(BuildingExtras, StairsUpAndDownAndACrosswalk) {
  worlds::BuildingOptions o;
  worlds::StairsSpec up;
  up.start_m = {1.0, 4.6};
  up.yaw_rad = 0.0;
  up.width_m = 0.8;
  o.stairs.push_back(up);
  worlds::StairsSpec down = up;
  down.up = false;
  down.start_m = {1.0, 6.2};
  o.stairs.push_back(down);
  worlds::CrosswalkSpec zebra;
  zebra.centre_m = {9.5, 5.5};
  zebra.width_m = 1.6;
  o.crosswalks.push_back(zebra);
  const Built w = BuildCorridor("stairs", o);
  sim::MjModelPtr m = sim::LoadModelFromFile(w.summary.world_xml);
  sim::MjDataPtr d = sim::MakeData(*m);
  mj_forward(m.get(), d.get());
  // Up: the fourth step's top is 4 * 0.17 m high. Down: the fourth step's top is 0.68 m below.
  const double x4 = 1.0 + 0.28 * 3.5;
  EXPECT_NEAR(Ray(*m, *d, {x4, 4.6, 2.0}, {0, 0, -1}), 2.0 - 4 * 0.17, 1e-6);
  EXPECT_NEAR(Ray(*m, *d, {x4, 6.2, 2.0}, {0, 0, -1}), 2.0 + 4 * 0.17, 1e-6);
  // Past the flights, the floor is at 0 again; the stairwell's landing is 8 steps down.
  EXPECT_NEAR(Ray(*m, *d, {5.0, 6.2, 2.0}, {0, 0, -1}), 2.0, 1e-6);
  EXPECT_NEAR(Ray(*m, *d, {1.0 + 8 * 0.28 + 0.5, 6.2, 2.0}, {0, 0, -1}), 2.0 + 8 * 0.17, 1e-6);
  // Zebra stripes: 2 mm high, painted (rays see them, walkers do not collide).
  int stripes = 0;
  for (int g = 0; g < m->ngeom; ++g) {
    const char* name = mj_id2name(m.get(), mjOBJ_GEOM, g);
    if (name && std::string(name).rfind("crosswalk_", 0) == 0) {
      ++stripes;
      EXPECT_EQ(m->geom_contype[g], 0);
    }
  }
  EXPECT_EQ(stripes, 4);
  // A downward flight must run along an axis.
  worlds::BuildingOptions bad = o;
  bad.stairs[1].yaw_rad = 0.3;
  EXPECT_THROW(bad.Validate(), wf::InputError);
}

TEST(BuildingExtras, MeshFurnitureFromAsciiStlObjAndPlyLoadsWithABoxProxy) {
  const auto dir = wftest::FreshTempDir("meshes");
  // A concave L-shaped prism as ASCII STL (two boxes' worth of faces is enough for assimp).
  worlds::TriangleMesh l;
  worlds::AppendBox(l, {0.3, 0.1, 0.4}, 0.0, {0.3, 0.1, 0.4});
  worlds::AppendBox(l, {0.1, 0.5, 0.4}, 0.0, {0.1, 0.3, 0.4});
  std::ofstream stl(dir / "chair.stl");
  stl << "solid chair\n";
  for (const auto& t : l.triangles) {
    stl << " facet normal 0 0 0\n  outer loop\n";
    for (int k = 0; k < 3; ++k) {
      const auto& v = l.vertices[t[k]];
      stl << "   vertex " << v.x() << " " << v.y() << " " << v.z() << "\n";
    }
    stl << "  endloop\n endfacet\n";
  }
  stl << "endsolid chair\n";
  stl.close();
  std::ofstream(dir / "table.obj") << worlds::MeshToObj(l);
  std::ofstream ply(dir / "bin.ply");
  ply << "ply\nformat ascii 1.0\nelement vertex " << l.vertices.size()
      << "\nproperty float x\nproperty float y\nproperty float z\nelement face " << l.triangles.size()
      << "\nproperty list uchar int vertex_indices\nend_header\n";
  for (const auto& v : l.vertices) ply << v.x() << " " << v.y() << " " << v.z() << "\n";
  for (const auto& t : l.triangles) ply << "3 " << t.x() << " " << t.y() << " " << t.z() << "\n";
  ply.close();

  worlds::BuildingOptions o;
  double x = 1.0;
  for (const char* f : {"chair.stl", "table.obj", "bin.ply"}) {
    const worlds::TriangleMesh mesh = worlds::LoadMeshFile(dir / f);
    EXPECT_EQ(mesh.triangles.size(), 24u) << f;
    EXPECT_NEAR(worlds::MeshHalfSize(mesh).z(), 0.4, 1e-5) << f;
    worlds::ObstacleSpec s;
    s.shape = worlds::ObstacleSpec::Shape::kMesh;
    s.mesh_file = dir / f;
    s.xy_m = {x, 5.5};
    x += 1.5;
    o.obstacles.push_back(s);
  }
  worlds::ObstacleSpec cyl;
  cyl.shape = worlds::ObstacleSpec::Shape::kCylinder;
  cyl.xy_m = {7.0, 5.0};
  cyl.half_size_m = {0.2, 0.2, 0.5};
  o.obstacles.push_back(cyl);
  const Built w = BuildCorridor("mesh_world", o);
  sim::MjModelPtr m = sim::LoadModelFromFile(w.summary.world_xml);
  sim::MjDataPtr d = sim::MakeData(*m);
  mj_forward(m.get(), d.get());
  // Two sign plates, the corridor's one visual wall mesh and three furniture meshes.
  EXPECT_EQ(w.summary.visual_meshes, 1);
  EXPECT_EQ(m->nmesh, 2 + 1 + 3);
  int proxies = 0, visuals = 0;
  for (int g = 0; g < m->ngeom; ++g) {
    const std::string name = mj_id2name(m.get(), mjOBJ_GEOM, g);
    if (name.rfind("furniture_", 0) == 0) {
      ++visuals;
      EXPECT_EQ(m->geom_type[g], mjGEOM_MESH);
      EXPECT_EQ(m->geom_contype[g], 0);  // visual only
    }
    if (name.rfind("proxy_", 0) == 0) {
      ++proxies;
      EXPECT_EQ(m->geom_group[g], 3);
    }
  }
  EXPECT_EQ(visuals, 3);
  EXPECT_EQ(proxies, 3);
  // The proxy is what a ray from the corridor centre meets: the L's bounding box, 0.4 m deep.
  {
    const mjtByte all[6] = {1, 1, 1, 1, 0, 0};
    const mjtNum from[3] = {1.0, 5.5, 2.0}, down[3] = {0, 0, -1};
    int geom = -1;
    EXPECT_NEAR(mj_ray(m.get(), d.get(), from, down, all, 1, -1, &geom), 2.0 - 0.8, 1e-4);
    EXPECT_EQ(m->geom_group[geom], 3);
  }
  // Unreadable meshes are a one-line input error.
  std::ofstream(dir / "junk.stl") << "this is not a mesh";
  try {
    worlds::LoadMeshFile(dir / "junk.stl");
    FAIL() << "expected InputError";
  } catch (const wf::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("assimp cannot read mesh"), std::string::npos) << e.what();
    EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos);
  }
}

TEST(OccupancyGrid, WallsAreOccupiedAndTheCorridorIsFree) {
  const BuildingModel b = BuildingModel::FromTruth(wftest::CorridorTruth());
  const worlds::OccupancyGrid g = worlds::MakeOccupancyGrid(b, {.resolution_m = 0.05, .margin_m = 0.5});
  EXPECT_TRUE(g.OccupiedAt({3.0, 4.0}));
  EXPECT_TRUE(g.OccupiedAt({3.0, 7.03}));
  EXPECT_FALSE(g.OccupiedAt({3.0, 5.0}));
  EXPECT_FALSE(g.OccupiedAt({2.0, 4.0}));  // door gap
  EXPECT_FALSE(g.OccupiedAt({3.0, 4.15}));
  const auto dir = wftest::FreshTempDir("grid");
  worlds::WriteOccupancyGrid(g, dir / "occupancy");
  const cv::Mat png = cv::imread((dir / "occupancy.png").string(), cv::IMREAD_UNCHANGED);
  EXPECT_EQ(png.cols, g.cells.cols);
  std::ifstream in(dir / "occupancy.json");
  const auto meta = nlohmann::json::parse(in);
  EXPECT_EQ(meta["resolution_m"], 0.05);
  EXPECT_EQ(meta["width"], png.cols);
  EXPECT_EQ(meta["height"], png.rows);
  EXPECT_NEAR(meta["origin_m"][0].get<double>(), -0.725, 1e-9);
}

TEST(OccupancyGrid, MeshFurnitureCoversItsMeshBounds) {
  const auto dir = wftest::FreshTempDir("grid_mesh");
  worlds::TriangleMesh table;
  worlds::AppendBox(table, {0, 0, 0.4}, 0.0, {0.5, 0.3, 0.4});  // 1.0 x 0.6 m footprint
  std::ofstream(dir / "table.obj") << worlds::MeshToObj(table);
  worlds::BuildingOptions o;
  worlds::ObstacleSpec s;
  s.shape = worlds::ObstacleSpec::Shape::kMesh;
  s.mesh_file = dir / "table.obj";
  s.xy_m = {6.0, 5.5};
  o.obstacles.push_back(s);
  const worlds::OccupancyGrid g =
      worlds::MakeOccupancyGrid(BuildingModel::FromTruth(wftest::CorridorTruth(), o), {.resolution_m = 0.02});
  // The spec's default half sizes (0.25 m) would leave these free.
  EXPECT_TRUE(g.OccupiedAt({6.45, 5.5}));
  EXPECT_TRUE(g.OccupiedAt({5.55, 5.75}));
  EXPECT_FALSE(g.OccupiedAt({6.55, 5.5}));
  EXPECT_FALSE(g.OccupiedAt({6.0, 5.85}));
}

TEST(MeshExport, GltfAndObjOfTheBuildingReadBack) {
  const BuildingModel b = BuildingModel::FromTruth(wftest::CorridorTruth());
  const auto parts = worlds::BuildingTriangles(b, true, {});
  size_t triangles = 0;
  for (const auto& p : parts) triangles += p.triangles.size();
  const auto dir = wftest::FreshTempDir("export");
  for (const auto& [format, name] : {std::pair{worlds::MeshFormat::kObj, "b.obj"},
                                     std::pair{worlds::MeshFormat::kGltf, "b.gltf"}}) {
    worlds::ExportMeshes(parts, format, dir / name);
    const worlds::TriangleMesh back = worlds::LoadMeshFile(dir / name);
    EXPECT_EQ(back.triangles.size(), triangles) << name;
  }
  // Written atomically through a staging folder that does not stay behind.
  std::vector<std::string> names;
  for (const auto& e : std::filesystem::directory_iterator(dir)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  EXPECT_EQ(names, (std::vector<std::string>{"b.bin", "b.gltf", "b.obj"}));
  EXPECT_THROW(worlds::ExportMeshes(parts, worlds::MeshFormat::kObj, dir / "no" / "such" / "b.obj"), wf::InputError);
  EXPECT_THROW(worlds::ParseMeshFormat("fbx", "--format"), wf::InputError);
}

// ---- The real CMU-Q corridor plan --------------------------------------------------------------

constexpr double kCsScale = 0.02;  // door leaves ~45 px wide = 0.9 m

TEST(RealPlan, CsCorridorNodesAreFreeAndDoorsPassable) {
  WF_REQUIRE_SHARED_DATA("floorplans_cmuq");
  const auto data = wftest::SharedDataDir() / "floorplans_cmuq";
  const BuildingModel b = BuildingModel::FromPlanImage(data / "CS-corridor-labelled.png",
                                                       data / "CS-Corridor.json", kCsScale);
  const auto dir = wftest::FreshTempDir("cs");
  const worlds::MjcfSummary s = worlds::WriteMjcfWorld(b, dir);
  EXPECT_LT(s.geoms, 400);
  EXPECT_GT(s.wall_boxes, 40);
  sim::MjModelPtr m = sim::LoadModelFromFile(s.world_xml);
  sim::MjDataPtr d = sim::MakeData(*m);
  mj_forward(m.get(), d.get());
  std::ifstream in(data / "CS-Corridor.json");
  const auto graph = nlohmann::json::parse(in);
  const double H = 3141;
  int free_nodes = 0;
  for (const auto& n : graph["nodes"]) {
    const std::string name = n["name"];
    if (name.find("_door") != std::string::npos) continue;
    const Eigen::Vector3d p(n["x"].get<double>() * kCsScale, (H - 1 - n["y"].get<double>()) * kCsScale, 1.0);
    EXPECT_FALSE(InsideAnyWall(*m, *d, p)) << name << " at " << p.transpose();
    // And not squeezed against a wall: 0.2 m clear in eight directions.
    for (int k = 0; k < 8; ++k) {
      const double a = k * M_PI / 4;
      const double r = Ray(*m, *d, p, {std::cos(a), std::sin(a), 0});
      EXPECT_TRUE(r < 0 || r > 0.2) << name << " direction " << k << ": " << r;
    }
    ++free_nodes;
  }
  EXPECT_GT(free_nodes, 30);
  ASSERT_EQ(b.doors().size(), 25u);
  // Doors sit in the gaps the plan draws: snapped doors are as wide as a drawn door, centred within
  // the search radius of their annotated node.
  int snapped = 0;
  for (const auto& door : b.doors()) {
    if (!door.snapped_to_gap) continue;
    ++snapped;
    EXPECT_GE(door.width_m, 0.6) << door.room;
    EXPECT_LE(door.width_m, 3.0) << door.room;
  }
  // 16 of 25 today; the rest are door nodes whose drawn gap the wall extraction does not delimit
  // (leaves drawn in line with the wall), which get a cleared passage instead.
  std::printf("%d of %zu doors snapped to a drawn gap\n", snapped, b.doors().size());
  EXPECT_GE(snapped, 14);
  wftest::CapsuleProbe probe(s.world_xml);
  for (const auto& door : b.doors()) {
    const Eigen::Vector2d a = door.centre_m + door.to_corridor * 0.8, c = door.centre_m - door.to_corridor * 0.8;
    EXPECT_EQ(probe.Hits(a, c), 0) << door.room << " door at " << door.centre_m.transpose();
  }
}

TEST(RealPlan, BadInputsAreOneLineErrors) {
  const auto dir = wftest::FreshTempDir("bad_real");
  const auto expect_error = [](auto&& f, const std::string& needle) {
    try {
      f();
      ADD_FAILURE() << "expected InputError containing " << needle;
    } catch (const wf::InputError& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
      EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos);
    }
  };
  std::ofstream(dir / "graph.json") << R"({"nodes":[{"id":1,"name":"601","x":10,"y":10}],"edges":[]})";
  std::ofstream(dir / "far.json") << R"({"nodes":[{"id":1,"name":"601","x":900,"y":10}],"edges":[]})";
  std::ofstream(dir / "text.png") << "not an image";
  cv::imwrite((dir / "white.png").string(), cv::Mat(200, 300, CV_8UC3, cv::Scalar(255, 255, 255)));
  cv::Mat plan(200, 300, CV_8UC1, cv::Scalar(255));
  cv::rectangle(plan, {20, 20}, {280, 180}, cv::Scalar(0), 6);
  cv::imwrite((dir / "plan.png").string(), plan);
  expect_error([&] { BuildingModel::FromPlanImage(dir / "text.png", dir / "graph.json", 0.02); },
               "not an image");
  expect_error([&] { BuildingModel::FromPlanImage(dir / "white.png", dir / "graph.json", 0.02); },
               "no dark lines");
  expect_error([&] { BuildingModel::FromPlanImage(dir / "plan.png", dir / "far.json", 0.02); },
               "lies outside the 300x200 image");
  expect_error([&] { BuildingModel::FromPlanImage(dir / "plan.png", dir / "graph.json", 0.0); },
               "scale_m_per_px = 0");
  // The good case of the same small plan works: four walls.
  EXPECT_EQ(BuildingModel::FromPlanImage(dir / "plan.png", dir / "graph.json", 0.02).walls().size(), 4u);
}

}  // namespace
