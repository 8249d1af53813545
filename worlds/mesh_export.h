// Triangle meshes: loading furniture meshes of any format assimp reads, writing OBJ that MuJoCo
// 2.2.2 loads, and exporting a whole building as one mesh file (glTF 2.0 or OBJ) for Blender or
// MeshLab.
//
// Units are metres, frame is the world frame (z up) unless said otherwise. Thread-safe (each call
// owns its assimp importer/exporter).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "worlds/building.h"

namespace worlds {

struct TriangleMesh {
  std::string name;
  std::vector<Eigen::Vector3f> vertices;
  std::vector<Eigen::Vector3i> triangles;  // counter-clockwise seen from outside
  Eigen::Vector3f rgb{0.8f, 0.8f, 0.8f};
};

// Loads every mesh of the file, with node transforms applied, triangulated, scaled by `scale`, and
// recentred so that its bounding box is centred on the origin in x and y and stands on z = 0.
// Throws wf::InputError "<path>: assimp cannot read mesh: <reason>" for a missing, unreadable or
// empty file.
TriangleMesh LoadMeshFile(const std::filesystem::path& path, double scale = 1.0);
// Half sizes of the mesh's bounding box (after LoadMeshFile: centred, standing on z = 0).
Eigen::Vector3d MeshHalfSize(const TriangleMesh& mesh);
// Wavefront OBJ text (v and f lines only; deterministic).
std::string MeshToObj(const TriangleMesh& mesh);

// Triangles of the building's solids (boxes, cylinders as 24-gons, meshes of mesh obstacles given
// in obstacle order) and sign plates, one TriangleMesh per role.
std::vector<TriangleMesh> BuildingTriangles(const BuildingModel& building, bool ceiling,
                                            const std::vector<TriangleMesh>& obstacle_meshes);

enum class MeshFormat { kGltf, kObj };
// Parses "gltf" or "obj"; throws wf::InputError naming `field` otherwise.
MeshFormat ParseMeshFormat(const std::string& text, const std::string& field);
// Writes the parts as one scene (one node and material per part) to `path`; glTF 2.0 writes `path`
// plus a .bin beside it. Atomic: the files are written in a staging folder beside `path` and renamed
// into place (the .bin first), so a `path` present is complete. On failure nothing is left at `path`
// and wf::InputError names it.
void ExportMeshes(const std::vector<TriangleMesh>& parts, MeshFormat format,
                  const std::filesystem::path& path);

// Box and cylinder triangles (appended to `mesh`), in the world frame.
void AppendBox(TriangleMesh& mesh, const Eigen::Vector3d& centre_m, double yaw_rad,
               const Eigen::Vector3d& half_size_m);
void AppendCylinder(TriangleMesh& mesh, const Eigen::Vector3d& centre_m, double radius_m,
                    double half_height_m);

}  // namespace worlds
