// The scenario loader (scenarios/scenario.cc, yaml-cpp underneath) on arbitrary text: it either
// returns a Scenario whose values lie within their declared ranges or throws wf::InputError; any other
// exception, a crash or undefined behaviour is a bug.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "common/error.h"
#include "scenarios/scenario.h"
#include "scenarios/tunables.h"
#include "worlds/mesh_export.h"

// Mesh files are assimp's to parse, not this target's: the loader's mesh check reports them as
// unreadable here (a fuzzed path names no real mesh anyway).
namespace worlds {
TriangleMesh LoadMeshFile(const std::filesystem::path& path, double) {
  throw wf::InputError(path.string() + ": meshes are not read by the scenario fuzz target");
}
}  // namespace worlds

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const scenarios::Scenario s = scenarios::ParseScenario(text, "/nonexistent/fuzz.yaml");
    for (const scenarios::Tunable& t : scenarios::Tunables()) {
      if (t.type != scenarios::TunableType::kReal && t.type != scenarios::TunableType::kInteger) continue;
      if (!s.generate && t.Section() == "world.generate") continue;  // a real plan's scale has its own range
      const std::string v = t.ValueText(s);
      if (v == "none") continue;
      const double x = std::strtod(v.c_str(), nullptr);
      if (!std::isfinite(x) || x < t.min || x > t.max) {
        std::fprintf(stderr, "%s = %s accepted outside %s\n", t.key.c_str(), v.c_str(), t.RangeText().c_str());
        std::abort();
      }
    }
    if (s.goal.empty()) std::abort();
  } catch (const wf::InputError&) {
  }
  return 0;
}
