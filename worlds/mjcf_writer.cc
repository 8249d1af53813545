#include "worlds/mjcf_writer.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <sstream>

#include <Eigen/Geometry>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "common/atomic_file.h"
#include "common/error.h"
#include "worlds/mesh_export.h"
#include "worlds/sign_texture.h"

namespace worlds {
namespace {

// Fixed-precision numbers with trailing zeros trimmed: deterministic and readable.
std::string F(double v) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.5f", v);
  std::string s = buf;
  while (!s.empty() && s.back() == '0') s.pop_back();
  if (!s.empty() && s.back() == '.') s.pop_back();
  if (s == "-0") s = "0";
  return s;
}
std::string V(const Eigen::Vector3d& v) { return F(v.x()) + " " + F(v.y()) + " " + F(v.z()); }

// Names safe for MJCF and file names.
std::string Sanitise(const std::string& text) {
  std::string out;
  for (char c : text) out += std::isalnum(static_cast<unsigned char>(c)) ? c : '_';
  return out.empty() ? "_" : out;
}

void WritePng(const std::filesystem::path& path, const cv::Mat& image) {
  std::vector<unsigned char> bytes;
  // Fixed compression level so that the bytes do not depend on OpenCV's defaults.
  cv::imencode(".png", image, bytes, {cv::IMWRITE_PNG_COMPRESSION, 6});
  wf::WriteFileAtomically(path, bytes);
}

// The plate of worlds/demo: 0.30 x 0.20 m, 8 mm thick, face along -y carrying the texture.
constexpr const char* kSignPlateObj = R"(# Sign plate: 0.30 m wide, 0.20 m high, 8 mm thick, face along -y (u across, v up).
v -0.15 -0.004 -0.10
v  0.15 -0.004 -0.10
v  0.15 -0.004  0.10
v -0.15 -0.004  0.10
v -0.15  0.004 -0.10
v  0.15  0.004 -0.10
v  0.15  0.004  0.10
v -0.15  0.004  0.10
vt 0 0
vt 1 0
vt 1 1
vt 0 1
vt 0.01 0.01
vn 0 -1 0
vn 0 1 0
vn 1 0 0
vn -1 0 0
vn 0 0 1
vn 0 0 -1
f 1/1/1 2/2/1 3/3/1
f 1/1/1 3/3/1 4/4/1
f 6/5/2 5/5/2 8/5/2
f 6/5/2 8/5/2 7/5/2
f 2/5/3 6/5/3 7/5/3
f 2/5/3 7/5/3 3/5/3
f 5/5/4 1/5/4 4/5/4
f 5/5/4 4/5/4 8/5/4
f 4/5/5 3/5/5 7/5/5
f 4/5/5 7/5/5 8/5/5
f 5/5/6 6/5/6 2/5/6
f 5/5/6 2/5/6 1/5/6
)";

// Visual meshes: the faces of many static boxes in one OBJ, in world coordinates, each face with its
// own four vertices, its normal and UVs in metres / repeat_m along the face (vertical faces: u along
// the face's horizontal direction in world coordinates, v = z; horizontal faces: u = x, v = y), so
// the 2D texture repeats every repeat_m on every wall whatever its length, and lines up across boxes
// that continue each other. Boxes stay closed: MuJoCo computes a mesh's volume.
constexpr double kWallRepeatM = 1.0, kFloorRepeatM = 2.0;

struct VisualMesh {
  std::string obj;
  int vertices = 0;
  int boxes = 0;
};

void AppendBoxFaces(VisualMesh& mesh, const Solid& s, double repeat_m) {
  const double c = std::cos(s.yaw_rad), sn = std::sin(s.yaw_rad);
  const Eigen::Vector3d ax(c, sn, 0), ay(-sn, c, 0), az(0, 0, 1);
  const Eigen::Vector3d h = s.half_size_m;
  const Eigen::Vector3d axes[3] = {ax, ay, az};
  char line[256];
  for (int k = 0; k < 3; ++k) {
    for (int sign : {1, -1}) {
      // Face normal n = sign * axes[k]; (t1, t2) spans the face with t1 x t2 = n (counter-clockwise).
      const Eigen::Vector3d n = sign * axes[k];
      const Eigen::Vector3d t1 = sign * axes[(k + 1) % 3], t2 = axes[(k + 2) % 3];
      const double h1 = h[(k + 1) % 3], h2 = h[(k + 2) % 3];
      const Eigen::Vector3d centre = s.centre_m + n * h[k];
      // The texture's axes: horizontal faces use world x, y; vertical faces a horizontal world
      // direction along the face and z up.
      Eigen::Vector3d tu, tv;
      if (std::abs(n.z()) > 0.5) {
        tu = {1, 0, 0};
        tv = {0, 1, 0};
      } else {
        tu = Eigen::Vector3d(0, 0, 1).cross(n);  // horizontal, along the face
        tv = {0, 0, 1};
      }
      const std::pair<double, double> corners[4] = {{-1, -1}, {1, -1}, {1, 1}, {-1, 1}};
      for (const auto& [a, b] : corners) {
        const Eigen::Vector3d p = centre + t1 * (a * h1) + t2 * (b * h2);
        std::snprintf(line, sizeof line, "v %s %s %s\nvt %s %s\n", F(p.x()).c_str(), F(p.y()).c_str(),
                      F(p.z()).c_str(), F(p.dot(tu) / repeat_m).c_str(),
                      F(p.dot(tv) / repeat_m).c_str());
        mesh.obj += line;
      }
      std::snprintf(line, sizeof line, "vn %s %s %s\n", F(n.x()).c_str(), F(n.y()).c_str(), F(n.z()).c_str());
      mesh.obj += line;
      const int v = mesh.vertices + 1, vn = mesh.vertices / 4 + 1;
      std::snprintf(line, sizeof line, "f %d/%d/%d %d/%d/%d %d/%d/%d\nf %d/%d/%d %d/%d/%d %d/%d/%d\n", v, v, vn,
                    v + 1, v + 1, vn, v + 2, v + 2, vn, v, v, vn, v + 2, v + 2, vn, v + 3, v + 3, vn);
      mesh.obj += line;
      mesh.vertices += 4;
    }
  }
  ++mesh.boxes;
}

// Wall boxes are grouped by the square cell (kChunkM a side) their centre falls in: a few meshes per
// floor, each small enough that mj_ray's bounding-sphere test skips most of them.
constexpr double kChunkM = 16.0;

}  // namespace

void MjcfOptions::Validate() const {
  if (texture_px < 64 || texture_px > 2048) {
    throw wf::InputError("mjcf.texture_px = " + std::to_string(texture_px) + ": must be in [64, 2048]");
  }
  if (model_name.empty()) throw wf::InputError("mjcf.model_name is empty");
}

// Draws `paint(offset)` at the offsets that make it wrap around the edges of a size x size image
// (the primitive must fit in a box of `reach` pixels around its anchor `p`).
template <typename Paint>
void DrawWrapped(int size, const cv::Point& p, int reach, Paint&& paint) {
  for (int dy : {-size, 0, size}) {
    for (int dx : {-size, 0, size}) {
      const cv::Point q = p + cv::Point(dx, dy);
      if (q.x + reach < 0 || q.y + reach < 0 || q.x - reach >= size || q.y - reach >= size) continue;
      paint(cv::Point(dx, dy));
    }
  }
}

// Painted plaster covering 1 m of wall, tiling seamlessly (periodic blotches, and speckles and scuffs
// that wrap around the edges): blotches of ~10-20 cm, speckles of 0.5-1.5 cm and scuffs of 5-25 cm,
// so that every patch of wall has corners and texture for a feature tracker at 0.5-5 m.
cv::Mat MakeWallTexture(int size, unsigned seed) {
  cv::RNG rng(seed * 7919u + 17u);
  constexpr int kCells = 8, kPad = 3;
  const int cell = std::max(1, size / kCells);
  cv::Mat low(kCells, kCells, CV_32F), padded, smooth;
  rng.fill(low, cv::RNG::UNIFORM, -1.0, 1.0);
  cv::copyMakeBorder(low, padded, kPad, kPad, kPad, kPad, cv::BORDER_WRAP);
  cv::resize(padded, smooth, {(kCells + 2 * kPad) * cell, (kCells + 2 * kPad) * cell}, 0, 0, cv::INTER_CUBIC);
  smooth = smooth(cv::Rect(kPad * cell, kPad * cell, kCells * cell, kCells * cell)).clone();
  if (smooth.cols != size) cv::resize(smooth, smooth, {size, size}, 0, 0, cv::INTER_LINEAR);
  cv::Mat out(size, size, CV_8UC3);
  for (int y = 0; y < size; ++y) {
    for (int x = 0; x < size; ++x) {
      const float b = 22.0f * smooth.at<float>(y, x);
      out.at<cv::Vec3b>(y, x) = cv::Vec3b(cv::saturate_cast<uchar>(178 + b), cv::saturate_cast<uchar>(196 + b),
                                          cv::saturate_cast<uchar>(208 + b));
    }
  }
  const double px_per_cm = size / 100.0;
  const auto cm = [&](double lo, double hi) {
    return std::max(1, static_cast<int>(std::lround(rng.uniform(lo, hi) * px_per_cm)));
  };
  for (int i = 0; i < 900; ++i) {
    const cv::Point p(rng.uniform(0, size), rng.uniform(0, size));
    const int r = cm(0.25, 0.75), shade = rng.uniform(60, 150);
    DrawWrapped(size, p, r, [&](const cv::Point& o) {
      cv::circle(out, p + o, r, cv::Scalar(shade, shade + 8, shade + 14), -1, cv::LINE_8);
    });
  }
  for (int i = 0; i < 40; ++i) {
    const cv::Point a(rng.uniform(0, size), rng.uniform(0, size));
    const auto signed_cm = [&](double hi) { return static_cast<int>(std::lround(rng.uniform(-hi, hi) * px_per_cm)); };
    const cv::Point b = a + cv::Point(signed_cm(25), signed_cm(6));
    const int shade = rng.uniform(90, 150), width = cm(0.2, 0.6);
    DrawWrapped(size, a, static_cast<int>(cv::norm(b - a)) + width, [&](const cv::Point& o) {
      cv::line(out, a + o, b + o, cv::Scalar(shade, shade, shade + 10), width, cv::LINE_8);
    });
  }
  return out;
}

// Terrazzo tiles: 4 x 4 tiles with grout lines and coloured chips.
cv::Mat MakeFloorTexture(int size, unsigned seed) {
  cv::RNG rng(seed * 104729u + 3u);
  cv::Mat out(size, size, CV_8UC3, cv::Scalar(120, 128, 138));
  const int tile = size / 4;
  for (int ty = 0; ty < 4; ++ty) {
    for (int tx = 0; tx < 4; ++tx) {
      const int shade = rng.uniform(-12, 12);
      cv::rectangle(out, {tx * tile, ty * tile}, {(tx + 1) * tile - 1, (ty + 1) * tile - 1},
                    cv::Scalar(120 + shade, 128 + shade, 138 + shade), -1);
    }
  }
  const int chips = size * size / 40;
  for (int i = 0; i < chips; ++i) {
    const cv::Point p(rng.uniform(0, size), rng.uniform(0, size));
    const int v = rng.uniform(40, 230);
    cv::circle(out, p, rng.uniform(1, 3), cv::Scalar(v, v - rng.uniform(0, 30), v - rng.uniform(0, 40)), -1,
               cv::LINE_8);
  }
  for (int k = 0; k <= 4; ++k) {
    const int c = std::min(size - 1, k * tile);
    cv::line(out, {c, 0}, {c, size - 1}, cv::Scalar(70, 72, 75), 2);
    cv::line(out, {0, c}, {size - 1, c}, cv::Scalar(70, 72, 75), 2);
  }
  return out;
}

MjcfSummary WriteMjcfWorld(const BuildingModel& building, const std::filesystem::path& out_dir,
                           const MjcfOptions& options) {
  options.Validate();
  wf::EnsureWritableDirectory(out_dir);
  const BuildingOptions& bo = building.options();

  // Mesh furniture first: an unreadable mesh must fail before anything is written.
  std::vector<MeshBounds> bounds(bo.obstacles.size());
  std::vector<std::string> mesh_files(bo.obstacles.size());
  std::vector<TriangleMesh> meshes(bo.obstacles.size());
  for (size_t i = 0; i < bo.obstacles.size(); ++i) {
    if (bo.obstacles[i].shape != ObstacleSpec::Shape::kMesh) continue;
    meshes[i] = LoadMeshFile(bo.obstacles[i].mesh_file, bo.obstacles[i].mesh_scale);
    bounds[i] = {Eigen::Vector3d::Zero(), MeshHalfSize(meshes[i])};
  }
  for (size_t i = 0; i < meshes.size(); ++i) {
    if (meshes[i].triangles.empty()) continue;
    mesh_files[i] = "mesh_" + std::to_string(i) + ".obj";
    wf::WriteFileAtomically(out_dir / mesh_files[i], MeshToObj(meshes[i]));
  }
  WritePng(out_dir / "wall.png", MakeWallTexture(options.texture_px, options.texture_seed));
  WritePng(out_dir / "floor.png", MakeFloorTexture(options.texture_px, options.texture_seed));
  wf::WriteFileAtomically(out_dir / "sign_plate.obj", std::string(kSignPlateObj));

  // Sign textures, one per distinct text (sorted for a stable asset order).
  std::map<std::string, std::string> sign_material;  // text -> material name
  for (const SignPlate& s : building.signs()) sign_material.emplace(s.text, "");
  for (auto& [text, material] : sign_material) {
    material = "sign_" + Sanitise(text);
    SignTextureOptions to;
    const bool wide = std::any_of(building.signs().begin(), building.signs().end(), [&](const SignPlate& p) {
      return p.text == text && p.width_m > 0.31;
    });
    if (wide) to.width_px = 450;
    WritePng(out_dir / (material + ".png"), RenderSignTexture(text, to));
  }

  const std::vector<Solid> solids = BuildingSolids(building, options.ceiling, bounds);
  const bool plane_floor = FloorOpenings(building).empty();
  const Eigen::Vector2d lo = building.min_m(), hi = building.max_m();
  const Eigen::Vector2d centre = (lo + hi) / 2;
  const double diagonal = (hi - lo).norm();
  constexpr double kExtent = 10.0;
  const double zfar = std::max(5.0, std::ceil(1.2 * (diagonal + 5.0) / kExtent));

  // Batched visual meshes of the static textured boxes (walls by chunk, floor slabs).
  const bool batch = options.visual_wall_meshes;
  const auto batched = [&](const Solid& s) {
    return batch && s.shape == Solid::Shape::kBox &&
           (s.role == Solid::Role::kWall || (s.role == Solid::Role::kFloor && !plane_floor));
  };
  std::map<std::pair<long, long>, VisualMesh> wall_chunks;
  VisualMesh floor_mesh;
  for (const Solid& s : solids) {
    if (!batched(s)) continue;
    if (s.role == Solid::Role::kFloor) {
      AppendBoxFaces(floor_mesh, s, kFloorRepeatM);
    } else {
      const std::pair<long, long> key(std::lround(std::floor(s.centre_m.x() / kChunkM)),
                                      std::lround(std::floor(s.centre_m.y() / kChunkM)));
      AppendBoxFaces(wall_chunks[key], s, kWallRepeatM);
    }
  }
  std::vector<std::pair<std::string, std::string>> visual_meshes;  // (name, material)
  for (auto& [key, mesh] : wall_chunks) {
    const std::string name = "walls_visual_" + std::to_string(visual_meshes.size());
    wf::WriteFileAtomically(out_dir / (name + ".obj"),
                            "# " + std::to_string(mesh.boxes) + " wall boxes (written by wayfinder)\n" + mesh.obj);
    visual_meshes.push_back({name, "wall_mesh"});
  }
  if (floor_mesh.boxes > 0) {
    wf::WriteFileAtomically(out_dir / "floor_visual.obj",
                            "# " + std::to_string(floor_mesh.boxes) + " floor slabs (written by wayfinder)\n" +
                                floor_mesh.obj);
    visual_meshes.push_back({"floor_visual", "floor_mesh"});
  }

  std::ostringstream x;
  x << "<!-- Wayfinder world: " << building.source() << ". Written by worlds::WriteMjcfWorld;\n"
    << "     metres, radians, z up; extent pinned so that near/far planes are 0.1 m / " << F(zfar * kExtent)
    << " m. -->\n";
  x << "<mujoco model=\"" << Sanitise(options.model_name) << "\">\n";
  x << "  <compiler angle=\"radian\"/>\n";
  x << "  <statistic extent=\"" << F(kExtent) << "\" center=\"" << F(centre.x()) << " " << F(centre.y())
    << " 1.35\"/>\n";
  x << "  <visual>\n    <map znear=\"0.01\" zfar=\"" << F(zfar) << "\"/>\n"
    << "    <quality shadowsize=\"1024\" offsamples=\"0\"/>\n"
    << "    <headlight ambient=\"0.3 0.3 0.3\" diffuse=\"0.4 0.4 0.4\" specular=\"0 0 0\"/>\n  </visual>\n";
  x << "  <asset>\n";
  x << "    <texture name=\"floor_tex\" type=\"2d\" file=\"floor.png\"/>\n";
  x << "    <material name=\"floor\" texture=\"floor_tex\" texrepeat=\"0.5 0.5\" texuniform=\"true\"/>\n";
  if (batch) {
    // 2D textures on UV-mapped meshes: cheaper to sample on llvmpipe than cube maps, and metric.
    x << "    <texture name=\"wall_tex\" type=\"2d\" file=\"wall.png\"/>\n";
    x << "    <material name=\"wall_mesh\" texture=\"wall_tex\"/>\n";
    x << "    <material name=\"floor_mesh\" texture=\"floor_tex\"/>\n";
    for (const auto& [name, material] : visual_meshes) {
      x << "    <mesh name=\"" << name << "\" file=\"" << name << ".obj\"/>\n";
    }
  } else {
    x << "    <texture name=\"wall_tex\" type=\"cube\" file=\"wall.png\"/>\n";
    x << "    <texture name=\"floor_cube_tex\" type=\"cube\" file=\"floor.png\"/>\n";
    x << "    <material name=\"wall\" texture=\"wall_tex\"/>\n";
    x << "    <material name=\"floor_box\" texture=\"floor_cube_tex\"/>\n";
  }
  x << "    <material name=\"ceiling\" rgba=\"0.92 0.92 0.9 1\"/>\n";
  x << "    <material name=\"stairs\" rgba=\"0.62 0.56 0.5 1\"/>\n";
  x << "    <material name=\"crosswalk\" rgba=\"0.96 0.96 0.94 1\"/>\n";
  x << "    <material name=\"obstacle\" rgba=\"0.8 0.18 0.12 1\"/>\n";
  x << "    <material name=\"furniture\" rgba=\"0.55 0.4 0.26 1\"/>\n";
  x << "    <mesh name=\"sign_plate\" file=\"sign_plate.obj\"/>\n";
  x << "    <mesh name=\"sign_plate_wide\" file=\"sign_plate.obj\" scale=\"1.5 1 1\"/>\n";
  for (const auto& [text, material] : sign_material) {
    x << "    <texture name=\"" << material << "_tex\" type=\"2d\" file=\"" << material << ".png\"/>\n";
    x << "    <material name=\"" << material << "\" texture=\"" << material << "_tex\"/>\n";
  }
  for (size_t i = 0; i < mesh_files.size(); ++i) {
    if (!mesh_files[i].empty()) x << "    <mesh name=\"mesh_" << i << "\" file=\"" << mesh_files[i] << "\"/>\n";
  }
  x << "  </asset>\n  <worldbody>\n";
  x << "    <light name=\"sun_a\" directional=\"true\" pos=\"" << F(centre.x()) << " " << F(centre.y())
    << " 10\" dir=\"0.35 0.2 -1\" diffuse=\"0.35 0.35 0.33\" specular=\"0 0 0\" castshadow=\""
    << (options.shadows ? "true" : "false") << "\"/>\n";
  x << "    <light name=\"sun_b\" directional=\"true\" pos=\"" << F(centre.x()) << " " << F(centre.y())
    << " 10\" dir=\"-0.3 -0.4 -1\" diffuse=\"0.2 0.2 0.22\" specular=\"0 0 0\" castshadow=\"false\"/>\n";

  MjcfSummary summary;
  // The visual meshes come first: MuJoCo draws opaque geoms in model order, and walls drawn before
  // the floor and ceiling hide what lies behind them from llvmpipe's early depth test (about 10% of
  // a corridor frame's time).
  for (const auto& [name, material] : visual_meshes) {
    x << "    <geom name=\"" << name << "\" type=\"mesh\" mesh=\"" << name << "\" material=\"" << material
      << "\" contype=\"0\" conaffinity=\"0\"/>\n";
    ++summary.geoms;
    ++summary.visual_meshes;
  }
  std::map<Solid::Role, int> counters;
  const auto role_name = [](Solid::Role r) {
    switch (r) {
      case Solid::Role::kWall: return "wall";
      case Solid::Role::kFloor: return "floor";
      case Solid::Role::kCeiling: return "ceiling";
      case Solid::Role::kStairs: return "step";
      case Solid::Role::kCrosswalk: return "crosswalk";
      case Solid::Role::kObstacle: return "obstacle";
      case Solid::Role::kMeshVisual: return "furniture";
      case Solid::Role::kProxy: return "proxy";
    }
    return "solid";
  };
  const auto material = [](Solid::Role r) {
    switch (r) {
      case Solid::Role::kWall: return "wall";
      case Solid::Role::kFloor: return "floor_box";
      case Solid::Role::kCeiling: return "ceiling";
      case Solid::Role::kStairs: return "stairs";
      case Solid::Role::kCrosswalk: return "crosswalk";
      case Solid::Role::kObstacle: return "obstacle";
      default: return "furniture";
    }
  };
  for (const Solid& s : solids) {
    const std::string name = std::string(role_name(s.role)) + "_" + std::to_string(counters[s.role]++);
    x << "    <geom name=\"" << name << "\"";
    if (s.role == Solid::Role::kFloor && plane_floor) {
      x << " type=\"plane\" size=\"" << F(s.half_size_m.x()) << " " << F(s.half_size_m.y()) << " 0.1\" pos=\""
        << F(s.centre_m.x()) << " " << F(s.centre_m.y()) << " 0\" material=\"floor\"";
    } else if (s.shape == Solid::Shape::kMesh) {
      x << " type=\"mesh\" mesh=\"mesh_" << s.mesh_index << "\" pos=\"" << V(s.centre_m) << "\"";
    } else if (s.shape == Solid::Shape::kCylinder) {
      x << " type=\"cylinder\" size=\"" << F(s.half_size_m.x()) << " " << F(s.half_size_m.z()) << "\" pos=\""
        << V(s.centre_m) << "\"";
    } else {
      x << " type=\"box\" size=\"" << V(s.half_size_m) << "\" pos=\"" << V(s.centre_m) << "\"";
    }
    if (s.yaw_rad != 0.0) x << " euler=\"0 0 " << F(s.yaw_rad) << "\"";
    if (batched(s)) {
      x << " group=\"3\"";  // collision only: drawn by its visual mesh
    } else {
      if (!(s.role == Solid::Role::kFloor && plane_floor)) x << " material=\"" << material(s.role) << "\"";
      if (!s.collides) x << " contype=\"0\" conaffinity=\"0\"";
      if (!s.visible) x << " group=\"3\"";
    }
    x << "/>\n";
    ++summary.geoms;
    if (s.role == Solid::Role::kWall) ++summary.wall_boxes;
  }
  std::map<std::string, int> uses;
  for (const SignPlate& s : building.signs()) {
    const std::string base = (s.kind == "door" ? "sign_" : "landmark_") + Sanitise(s.text);
    const int k = uses[base]++;
    const std::string body = k == 0 ? base : base + "_" + std::to_string(k + 1);
    const double yaw = std::atan2(s.facing.x(), -s.facing.y());
    x << "    <body name=\"" << body << "\" pos=\"" << V(s.centre_m) << "\" euler=\"0 0 " << F(yaw) << "\">\n"
      << "      <geom name=\"" << body << "_plate\" type=\"mesh\" mesh=\""
      << (s.width_m > 0.31 ? "sign_plate_wide" : "sign_plate") << "\" material=\"" << sign_material[s.text]
      << "\" contype=\"0\" conaffinity=\"0\"/>\n    </body>\n";
    ++summary.geoms;
    ++summary.signs;
  }
  x << "  </worldbody>\n</mujoco>\n";
  summary.world_xml = out_dir / "world.xml";
  wf::WriteFileAtomically(summary.world_xml, x.str());
  return summary;
}

}  // namespace worlds
