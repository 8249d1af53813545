// `wayfinder world export`: the whole world as one mesh (glTF 2.0 or OBJ) for Blender or MeshLab.
//
// It reads the MJCF itself through MuJoCo (so it works on any world.xml, built here or not): every
// box, cylinder, plane and mesh geom of groups 0-2 becomes triangles in the world frame, one part per
// material. Textures are not exported; parts carry their material colour.
#include <CLI/CLI.hpp>

#include <cstdio>
#include <map>

#include "common/error.h"
#include "scenarios/cli/command.h"
#include "sim/mujoco_model.h"
#include "worlds/mesh_export.h"

namespace wfcli {
namespace {

class WorldExportCommand : public Command {
 public:
  void Configure(CLI::App& app) override {
    app.add_option("--world", world_, "MJCF world file (e.g. out/cs/world.xml)")->required();
    app.add_option("--format", format_, "gltf or obj")->required();
    app.add_option("--out", out_, "output mesh file (.gltf writes a .bin beside it)")->required();
  }

  int Run() override {
    const worlds::MeshFormat format = worlds::ParseMeshFormat(format_, "--format");
    sim::MjModelPtr m = sim::LoadModelFromFile(world_);
    sim::MjDataPtr d = sim::MakeData(*m);
    mj_forward(m.get(), d.get());
    std::map<int, worlds::TriangleMesh> parts;  // by material id (-1: none)
    for (int g = 0; g < m->ngeom; ++g) {
      if (m->geom_group[g] > 2) continue;
      const int mat = m->geom_matid[g];
      worlds::TriangleMesh& part = parts[mat];
      if (part.name.empty()) {
        const char* name = mat >= 0 ? mj_id2name(m.get(), mjOBJ_MATERIAL, mat) : nullptr;
        part.name = name ? name : "unnamed";
        const float* rgba = mat >= 0 ? m->mat_rgba + 4 * mat : m->geom_rgba + 4 * g;
        part.rgb = {rgba[0], rgba[1], rgba[2]};
      }
      Eigen::Matrix3d R;
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) R(r, c) = d->geom_xmat[9 * g + 3 * r + c];
      const Eigen::Vector3d p(d->geom_xpos[3 * g], d->geom_xpos[3 * g + 1], d->geom_xpos[3 * g + 2]);
      const double* size = m->geom_size + 3 * g;
      worlds::TriangleMesh local;
      switch (m->geom_type[g]) {
        case mjGEOM_BOX: worlds::AppendBox(local, Eigen::Vector3d::Zero(), 0, {size[0], size[1], size[2]}); break;
        case mjGEOM_PLANE: worlds::AppendBox(local, {0, 0, -0.005}, 0, {size[0], size[1], 0.005}); break;
        case mjGEOM_CYLINDER: worlds::AppendCylinder(local, Eigen::Vector3d::Zero(), size[0], size[1]); break;
        case mjGEOM_MESH: {
          const int id = m->geom_dataid[g];
          for (int v = 0; v < m->mesh_vertnum[id]; ++v) {
            const float* x = m->mesh_vert + 3 * (m->mesh_vertadr[id] + v);
            local.vertices.emplace_back(x[0], x[1], x[2]);
          }
          for (int f = 0; f < m->mesh_facenum[id]; ++f) {
            const int* t = m->mesh_face + 3 * (m->mesh_faceadr[id] + f);
            local.triangles.emplace_back(t[0], t[1], t[2]);
          }
          break;
        }
        default: continue;  // spheres, capsules: none in built worlds
      }
      const int base = static_cast<int>(part.vertices.size());
      for (const auto& v : local.vertices) part.vertices.push_back((R * v.cast<double>() + p).cast<float>());
      for (const auto& t : local.triangles) part.triangles.push_back(t + Eigen::Vector3i::Constant(base));
    }
    std::vector<worlds::TriangleMesh> list;
    size_t triangles = 0;
    for (auto& [id, part] : parts) {
      if (part.triangles.empty()) continue;
      triangles += part.triangles.size();
      list.push_back(std::move(part));
    }
    if (list.empty()) throw wf::InputError(world_ + ": no visible box, cylinder, plane or mesh geoms to export");
    worlds::ExportMeshes(list, format, out_);
    std::printf("exported %zu parts, %zu triangles from %s to %s\n", list.size(), triangles, world_.c_str(),
                out_.c_str());
    return 0;
  }

 private:
  std::string world_, format_, out_;
};

}  // namespace

WAYFINDER_COMMAND("world export", "export a world's geometry as one mesh (gltf or obj)", WorldExportCommand);

}  // namespace wfcli
