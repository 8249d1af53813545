// Owning handles for MuJoCo's C objects, and model loading that reports errors instead of exiting.
//
// MuJoCo's default error handler prints and calls exit(). `InstallMujocoErrorHandlers()` (called by
// every loader here) replaces it process-wide with one that throws `MujocoError`, and routes warnings
// to stderr. MuJoCo is C: an exception thrown out of it may leak what the failing call had allocated,
// which is acceptable for errors that end the run.
#pragma once

#include <filesystem>
#include <memory>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include <mujoco/mujoco.h>

namespace sim {

class MujocoError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct MjModelDeleter {
  void operator()(mjModel* m) const { mj_deleteModel(m); }
};
struct MjDataDeleter {
  void operator()(mjData* d) const { mj_deleteData(d); }
};
using MjModelPtr = std::unique_ptr<mjModel, MjModelDeleter>;
using MjDataPtr = std::unique_ptr<mjData, MjDataDeleter>;

// Idempotent; thread-safe.
void InstallMujocoErrorHandlers();

// Loads an MJCF file. Throws wf::InputError "<path>: <MuJoCo's message>" when the file is missing or
// MuJoCo rejects it.
MjModelPtr LoadModelFromFile(const std::filesystem::path& path);
// Loads MJCF text (tests embed small worlds this way). Assets are resolved against `asset_dir`.
MjModelPtr LoadModelFromString(std::string_view xml, const std::filesystem::path& asset_dir = {});

MjDataPtr MakeData(const mjModel& model);

// Id of the named object, or throws wf::InputError listing the names of that type that exist, e.g.
// `camera "front" not found; cameras: corridor, door`.
int RequireId(const mjModel& model, mjtObj type, std::string_view name);
std::vector<std::string> Names(const mjModel& model, mjtObj type);

}  // namespace sim
