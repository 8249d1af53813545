#include "scenarios/world_output.h"

#include <cstdio>

#include "common/atomic_file.h"
#include "sensors/depth_io.h"

namespace scenarios {

void WorldOutputOptions::Validate() const {
  mjcf.Validate();
  occupancy.Validate();
}

WrittenWorld WriteWorldFolder(const worlds::BuildingModel& building, const std::filesystem::path& dir,
                              const WorldOutputOptions& options) {
  options.Validate();
  WrittenWorld out;
  // The grid first: world.xml is the last file written, so its presence means a complete folder.
  wf::EnsureWritableDirectory(dir);
  worlds::WriteOccupancyGrid(worlds::MakeOccupancyGrid(building, options.occupancy), dir / "occupancy");
  out.occupancy_png = dir / "occupancy.png";
  out.mjcf = worlds::WriteMjcfWorld(building, dir, options.mjcf);
  char line[512];
  std::snprintf(line, sizeof(line),
                "built %s from %s: %d geoms (%d wall boxes), %zu doors, %d signs, footprint %.1f x %.1f m",
                out.mjcf.world_xml.c_str(), building.source().c_str(), out.mjcf.geoms,
                out.mjcf.wall_boxes, building.doors().size(), out.mjcf.signs,
                building.max_m().x() - building.min_m().x(), building.max_m().y() - building.min_m().y());
  out.summary = line;
  return out;
}

GeneratedWorld GenerateWorldFolder(const worlds::PlanGeneratorOptions& plan_options,
                                   const WorldOutputOptions& options, const std::filesystem::path& out) {
  plan_options.Validate();
  options.Validate();
  wf::EnsureWritableDirectory(out);
  GeneratedWorld g;
  g.plan = worlds::GeneratePlan(plan_options);
  sensors::WriteImageAtomically(out / "plan.png", g.plan.image);
  if (plan_options.snapshot) sensors::WriteImageAtomically(out / "plan_clean.png", g.plan.clean);
  worlds::WritePlanTruth(out / "plan_truth.json", g.plan.truth);
  const worlds::BuildingModel building = worlds::BuildingModel::FromTruth(g.plan.truth, options.building);
  g.world = WriteWorldFolder(building, out / "world", options);
  return g;
}

}  // namespace scenarios
