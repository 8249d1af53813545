#include "sim/mujoco_model.h"

#include <cstdio>
#include <cstring>
#include <fstream>
#include <mutex>
#include <sstream>

#include "common/error.h"

namespace sim {
namespace {

void ThrowingErrorHandler(const char* message) { throw MujocoError(std::string("MuJoCo: ") + message); }

void WarningHandler(const char* message) { std::fprintf(stderr, "MuJoCo warning: %s\n", message); }

std::string TypeName(mjtObj type) {
  switch (type) {
    case mjOBJ_CAMERA: return "camera";
    case mjOBJ_BODY: return "body";
    case mjOBJ_GEOM: return "geom";
    case mjOBJ_SITE: return "site";
    case mjOBJ_LIGHT: return "light";
    case mjOBJ_MATERIAL: return "material";
    case mjOBJ_TEXTURE: return "texture";
    case mjOBJ_MESH: return "mesh";
    default: return "object";
  }
}

int CountOf(const mjModel& m, mjtObj type) {
  switch (type) {
    case mjOBJ_CAMERA: return m.ncam;
    case mjOBJ_BODY: return m.nbody;
    case mjOBJ_GEOM: return m.ngeom;
    case mjOBJ_SITE: return m.nsite;
    case mjOBJ_LIGHT: return m.nlight;
    case mjOBJ_MATERIAL: return m.nmat;
    case mjOBJ_TEXTURE: return m.ntex;
    case mjOBJ_MESH: return m.nmesh;
    default: return 0;
  }
}

MjModelPtr LoadWithVfs(const char* filename, const mjVFS* vfs, const std::string& label) {
  InstallMujocoErrorHandlers();
  char error[1024] = "";
  mjModel* m = nullptr;
  try {
    m = mj_loadXML(filename, vfs, error, sizeof(error));
  } catch (const MujocoError& e) {
    throw wf::InputError(label + ": " + e.what());
  }
  if (!m) {
    std::string why = error;
    while (!why.empty() && (why.back() == '\n' || why.back() == ' ')) why.pop_back();
    // MuJoCo's messages span lines ("Error: ...\nElement 'x', line 3"); keep them on one.
    for (char& c : why) {
      if (c == '\n') c = ' ';
    }
    throw wf::InputError(label + ": " + (why.empty() ? "MuJoCo could not load the model" : why));
  }
  return MjModelPtr(m);
}

}  // namespace

void InstallMujocoErrorHandlers() {
  static std::once_flag once;
  std::call_once(once, [] {
    mju_user_error = ThrowingErrorHandler;
    mju_user_warning = WarningHandler;
  });
}

MjModelPtr LoadModelFromFile(const std::filesystem::path& path) {
  if (!std::filesystem::is_regular_file(path)) {
    throw wf::InputError(path.string() + ": world file not found");
  }
  return LoadWithVfs(path.c_str(), nullptr, path.string());
}

MjModelPtr LoadModelFromString(std::string_view xml, const std::filesystem::path& asset_dir) {
  // MuJoCo resolves assets relative to the model file's folder, so the text is placed there as a
  // virtual file; nothing is written to disk.
  const std::filesystem::path dir = asset_dir.empty() ? std::filesystem::current_path() : asset_dir;
  const std::string name = (dir / "wayfinder_inline_model.xml").string();
  auto vfs = std::make_unique<mjVFS>();
  mj_defaultVFS(vfs.get());
  if (mj_makeEmptyFileVFS(vfs.get(), name.c_str(), static_cast<int>(xml.size())) != 0) {
    throw wf::InputError("inline model: cannot create virtual file");
  }
  const int index = mj_findFileVFS(vfs.get(), name.c_str());
  std::memcpy(vfs->filedata[index], xml.data(), xml.size());
  MjModelPtr model;
  try {
    model = LoadWithVfs(name.c_str(), vfs.get(), "inline model");
  } catch (...) {
    mj_deleteVFS(vfs.get());
    throw;
  }
  mj_deleteVFS(vfs.get());
  return model;
}

MjDataPtr MakeData(const mjModel& model) {
  InstallMujocoErrorHandlers();
  mjData* d = mj_makeData(&model);
  WF_DEMAND(d != nullptr);
  return MjDataPtr(d);
}

std::vector<std::string> Names(const mjModel& model, mjtObj type) {
  std::vector<std::string> names;
  for (int i = 0; i < CountOf(model, type); ++i) {
    const char* n = mj_id2name(&model, type, i);
    names.emplace_back(n ? n : "");
  }
  return names;
}

int RequireId(const mjModel& model, mjtObj type, std::string_view name) {
  const int id = mj_name2id(&model, type, std::string(name).c_str());
  if (id >= 0) return id;
  std::ostringstream msg;
  msg << TypeName(type) << " \"" << name << "\" not found; ";
  const std::vector<std::string> names = Names(model, type);
  if (names.empty()) {
    msg << "the world has no " << TypeName(type) << "s";
  } else {
    msg << TypeName(type) << "s:";
    for (size_t i = 0; i < names.size(); ++i) msg << (i ? ", " : " ") << (names[i].empty() ? "(unnamed)" : names[i]);
  }
  throw wf::InputError(msg.str());
}

}  // namespace sim
