#include "worlds/mesh_export.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include <assimp/Exporter.hpp>
#include <assimp/Importer.hpp>
#include <assimp/material.h>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include "common/error.h"

namespace worlds {
namespace {

void Collect(const aiScene* scene, const aiNode* node, const aiMatrix4x4& parent, double scale,
             TriangleMesh& out) {
  const aiMatrix4x4 T = parent * node->mTransformation;
  for (unsigned m = 0; m < node->mNumMeshes; ++m) {
    const aiMesh* mesh = scene->mMeshes[node->mMeshes[m]];
    const int base = static_cast<int>(out.vertices.size());
    for (unsigned v = 0; v < mesh->mNumVertices; ++v) {
      const aiVector3D p = T * mesh->mVertices[v];
      out.vertices.emplace_back(p.x * scale, p.y * scale, p.z * scale);
    }
    for (unsigned f = 0; f < mesh->mNumFaces; ++f) {
      const aiFace& face = mesh->mFaces[f];
      if (face.mNumIndices != 3) continue;  // points and lines left by the triangulation
      out.triangles.emplace_back(base + face.mIndices[0], base + face.mIndices[1], base + face.mIndices[2]);
    }
  }
  for (unsigned c = 0; c < node->mNumChildren; ++c) Collect(scene, node->mChildren[c], T, scale, out);
}

std::string Fmt(float v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.5f", v);
  return buf;
}

}  // namespace

TriangleMesh LoadMeshFile(const std::filesystem::path& path, double scale) {
  const std::string name = path.string();
  if (!std::filesystem::is_regular_file(path)) {
    throw wf::InputError(name + ": assimp cannot read mesh: file not found");
  }
  Assimp::Importer importer;
  const aiScene* scene = importer.ReadFile(
      name, aiProcess_Triangulate | aiProcess_JoinIdenticalVertices | aiProcess_SortByPType);
  if (!scene || !scene->mRootNode || (scene->mFlags & AI_SCENE_FLAGS_INCOMPLETE)) {
    std::string why = importer.GetErrorString();
    if (why.empty()) why = "unknown format";
    for (char& c : why) if (c == '\n' || c == '\r') c = ' ';
    throw wf::InputError(name + ": assimp cannot read mesh: " + why);
  }
  TriangleMesh mesh;
  mesh.name = path.stem().string();
  Collect(scene, scene->mRootNode, aiMatrix4x4(), scale, mesh);
  if (mesh.triangles.empty()) throw wf::InputError(name + ": assimp cannot read mesh: no triangles in it");
  Eigen::Vector3f lo = Eigen::Vector3f::Constant(1e30f), hi = -lo;
  for (const auto& v : mesh.vertices) lo = lo.cwiseMin(v), hi = hi.cwiseMax(v);
  const Eigen::Vector3f shift((lo.x() + hi.x()) / 2, (lo.y() + hi.y()) / 2, lo.z());
  for (auto& v : mesh.vertices) v -= shift;
  return mesh;
}

Eigen::Vector3d MeshHalfSize(const TriangleMesh& mesh) {
  Eigen::Vector3f lo = Eigen::Vector3f::Constant(1e30f), hi = -lo;
  for (const auto& v : mesh.vertices) lo = lo.cwiseMin(v), hi = hi.cwiseMax(v);
  return ((hi - lo) / 2).cast<double>().cwiseMax(Eigen::Vector3d::Constant(1e-3));
}

std::string MeshToObj(const TriangleMesh& mesh) {
  std::string out = "# " + mesh.name + " (written by wayfinder)\n";
  for (const auto& v : mesh.vertices) out += "v " + Fmt(v.x()) + " " + Fmt(v.y()) + " " + Fmt(v.z()) + "\n";
  for (const auto& t : mesh.triangles) {
    out += "f " + std::to_string(t.x() + 1) + " " + std::to_string(t.y() + 1) + " " +
           std::to_string(t.z() + 1) + "\n";
  }
  return out;
}

void AppendBox(TriangleMesh& mesh, const Eigen::Vector3d& c, double yaw, const Eigen::Vector3d& h) {
  const double cs = std::cos(yaw), sn = std::sin(yaw);
  const int base = static_cast<int>(mesh.vertices.size());
  for (int i = 0; i < 8; ++i) {
    const double x = (i & 1 ? 1 : -1) * h.x(), y = (i & 2 ? 1 : -1) * h.y(), z = (i & 4 ? 1 : -1) * h.z();
    mesh.vertices.emplace_back(c.x() + cs * x - sn * y, c.y() + sn * x + cs * y, c.z() + z);
  }
  static const int kFaces[12][3] = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
                                    {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
  for (const auto& f : kFaces) mesh.triangles.emplace_back(base + f[0], base + f[1], base + f[2]);
}

void AppendCylinder(TriangleMesh& mesh, const Eigen::Vector3d& c, double r, double hh) {
  constexpr int kSides = 24;
  const int base = static_cast<int>(mesh.vertices.size());
  for (int i = 0; i < kSides; ++i) {
    const double a = 2 * M_PI * i / kSides;
    mesh.vertices.emplace_back(c.x() + r * std::cos(a), c.y() + r * std::sin(a), c.z() - hh);
    mesh.vertices.emplace_back(c.x() + r * std::cos(a), c.y() + r * std::sin(a), c.z() + hh);
  }
  const int bottom = static_cast<int>(mesh.vertices.size());
  mesh.vertices.emplace_back(c.x(), c.y(), c.z() - hh);
  mesh.vertices.emplace_back(c.x(), c.y(), c.z() + hh);
  for (int i = 0; i < kSides; ++i) {
    const int j = (i + 1) % kSides;
    const int a0 = base + 2 * i, a1 = a0 + 1, b0 = base + 2 * j, b1 = b0 + 1;
    mesh.triangles.emplace_back(a0, b0, b1);
    mesh.triangles.emplace_back(a0, b1, a1);
    mesh.triangles.emplace_back(bottom, b0, a0);
    mesh.triangles.emplace_back(bottom + 1, a1, b1);
  }
}

std::vector<TriangleMesh> BuildingTriangles(const BuildingModel& building, bool ceiling,
                                            const std::vector<TriangleMesh>& obstacle_meshes) {
  std::vector<MeshBounds> bounds;
  for (const auto& m : obstacle_meshes) bounds.push_back({Eigen::Vector3d::Zero(), MeshHalfSize(m)});
  const std::vector<Solid> solids = BuildingSolids(building, ceiling, bounds);
  struct Part {
    const char* name;
    Eigen::Vector3f rgb;
  };
  const Part parts[] = {{"walls", {0.82f, 0.80f, 0.74f}},  {"floor", {0.5f, 0.48f, 0.45f}},
                        {"ceiling", {0.92f, 0.92f, 0.92f}}, {"stairs", {0.6f, 0.55f, 0.5f}},
                        {"crosswalk", {0.95f, 0.95f, 0.95f}}, {"obstacles", {0.8f, 0.15f, 0.1f}},
                        {"furniture", {0.55f, 0.4f, 0.25f}}};
  std::vector<TriangleMesh> out(7);
  for (int i = 0; i < 7; ++i) out[i].name = parts[i].name, out[i].rgb = parts[i].rgb;
  for (const Solid& s : solids) {
    if (!s.visible) continue;
    const int part = std::min(static_cast<int>(s.role), 6);
    TriangleMesh& m = out[part];
    if (s.shape == Solid::Shape::kBox) {
      AppendBox(m, s.centre_m, s.yaw_rad, s.half_size_m);
    } else if (s.shape == Solid::Shape::kCylinder) {
      AppendCylinder(m, s.centre_m, s.half_size_m.x(), s.half_size_m.z());
    } else {
      WF_DEMAND(s.mesh_index >= 0 && s.mesh_index < static_cast<int>(obstacle_meshes.size()));
      const TriangleMesh& src = obstacle_meshes[s.mesh_index];
      const int base = static_cast<int>(m.vertices.size());
      const float cs = std::cos(s.yaw_rad), sn = std::sin(s.yaw_rad);
      for (const auto& v : src.vertices) {
        m.vertices.emplace_back(s.centre_m.x() + cs * v.x() - sn * v.y(),
                                s.centre_m.y() + sn * v.x() + cs * v.y(), s.centre_m.z() + v.z());
      }
      for (const auto& t : src.triangles) m.triangles.push_back(t + Eigen::Vector3i::Constant(base));
    }
  }
  TriangleMesh signs;
  signs.name = "signs";
  signs.rgb = {0.93f, 0.94f, 0.92f};
  for (const SignPlate& p : building.signs()) {
    const double yaw = std::atan2(p.facing.y(), p.facing.x());
    AppendBox(signs, p.centre_m, yaw, {0.004, p.width_m / 2, p.height_m / 2});
  }
  out.push_back(signs);
  std::erase_if(out, [](const TriangleMesh& m) { return m.triangles.empty(); });
  return out;
}

MeshFormat ParseMeshFormat(const std::string& text, const std::string& field) {
  if (text == "gltf") return MeshFormat::kGltf;
  if (text == "obj") return MeshFormat::kObj;
  throw wf::InputError(field + " = \"" + text + "\": must be gltf or obj");
}

void ExportMeshes(const std::vector<TriangleMesh>& parts, MeshFormat format,
                  const std::filesystem::path& path) {
  WF_DEMAND(!parts.empty());
  // Build an aiScene by hand: one mesh, one material and one child node per part.
  aiScene scene;
  scene.mRootNode = new aiNode("building");
  scene.mNumMeshes = scene.mNumMaterials = static_cast<unsigned>(parts.size());
  scene.mMeshes = new aiMesh*[parts.size()];
  scene.mMaterials = new aiMaterial*[parts.size()];
  scene.mRootNode->mNumChildren = static_cast<unsigned>(parts.size());
  scene.mRootNode->mChildren = new aiNode*[parts.size()];
  for (size_t i = 0; i < parts.size(); ++i) {
    const TriangleMesh& p = parts[i];
    aiMaterial* mat = new aiMaterial();
    const aiString mat_name(p.name);
    mat->AddProperty(&mat_name, AI_MATKEY_NAME);
    const aiColor4D colour(p.rgb.x(), p.rgb.y(), p.rgb.z(), 1.0f);
    mat->AddProperty(&colour, 1, AI_MATKEY_COLOR_DIFFUSE);
    mat->AddProperty(&colour, 1, AI_MATKEY_BASE_COLOR);
    scene.mMaterials[i] = mat;
    aiMesh* mesh = new aiMesh();
    mesh->mName = aiString(p.name);
    mesh->mMaterialIndex = static_cast<unsigned>(i);
    mesh->mPrimitiveTypes = aiPrimitiveType_TRIANGLE;
    mesh->mNumVertices = static_cast<unsigned>(p.vertices.size());
    mesh->mVertices = new aiVector3D[p.vertices.size()];
    for (size_t v = 0; v < p.vertices.size(); ++v) {
      mesh->mVertices[v] = aiVector3D(p.vertices[v].x(), p.vertices[v].y(), p.vertices[v].z());
    }
    mesh->mNumFaces = static_cast<unsigned>(p.triangles.size());
    mesh->mFaces = new aiFace[p.triangles.size()];
    for (size_t f = 0; f < p.triangles.size(); ++f) {
      aiFace& face = mesh->mFaces[f];
      face.mNumIndices = 3;
      face.mIndices = new unsigned[3]{static_cast<unsigned>(p.triangles[f].x()),
                                      static_cast<unsigned>(p.triangles[f].y()),
                                      static_cast<unsigned>(p.triangles[f].z())};
    }
    scene.mMeshes[i] = mesh;
    aiNode* node = new aiNode(p.name);
    node->mParent = scene.mRootNode;
    node->mNumMeshes = 1;
    node->mMeshes = new unsigned[1]{static_cast<unsigned>(i)};
    scene.mRootNode->mChildren[i] = node;
  }
  // Atomic: assimp writes into a fresh folder beside the target (glTF's .bin takes its name from the
  // target's stem, so the .gltf's reference stays valid), then the files are renamed into place, the
  // .bin before the .gltf. A failed export leaves nothing at `path`.
  const std::filesystem::path& target = path;
  const std::filesystem::path parent = target.has_parent_path() ? target.parent_path() : ".";
  const std::filesystem::path staging =
      parent / (".wayfinder_export_" + target.filename().string() + "_" + std::to_string(::getpid()));
  std::error_code ec;
  std::filesystem::remove_all(staging, ec);
  if (!std::filesystem::is_directory(parent)) {
    throw wf::InputError(path.string() + ": cannot write mesh: folder " + parent.string() + " does not exist");
  }
  if (!std::filesystem::create_directory(staging, ec) || ec) {
    throw wf::InputError(path.string() + ": cannot write mesh: folder " + parent.string() + " is not writable");
  }
  const std::filesystem::path staged = staging / target.filename();
  const char* id = format == MeshFormat::kGltf ? "gltf2" : "objnomtl";
  Assimp::Exporter exporter;
  if (exporter.Export(&scene, id, staged.string(), aiProcess_GenNormals) != aiReturn_SUCCESS) {
    std::filesystem::remove_all(staging, ec);
    throw wf::InputError(path.string() + ": cannot write mesh: " + exporter.GetErrorString());
  }
  std::vector<std::filesystem::path> files;
  for (const auto& entry : std::filesystem::directory_iterator(staging)) files.push_back(entry.path());
  std::sort(files.begin(), files.end(), [&](const auto& a, const auto& b) {
    return (a.filename() == target.filename()) < (b.filename() == target.filename());  // target last
  });
  for (const auto& f : files) {
    std::filesystem::rename(f, parent / f.filename(), ec);
    if (ec) {
      std::filesystem::remove_all(staging, ec);
      throw wf::InputError(path.string() + ": cannot write mesh: cannot move " + f.filename().string() + " into " +
                           parent.string());
    }
  }
  std::filesystem::remove_all(staging, ec);
}

}  // namespace worlds
