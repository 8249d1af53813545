// Writing a built building as a world folder: world.xml with its assets, and the occupancy grid.
// One place for `world build`, `world generate` and the scenario runner.
#pragma once

#include <filesystem>
#include <string>

#include "worlds/building.h"
#include "worlds/mjcf_writer.h"
#include "worlds/occupancy_grid.h"
#include "worlds/plan_generator.h"

namespace scenarios {

struct WorldOutputOptions {
  worlds::BuildingOptions building;
  worlds::MjcfOptions mjcf;
  worlds::OccupancyGridOptions occupancy;
  void Validate() const;
};

struct WrittenWorld {
  worlds::MjcfSummary mjcf;
  std::filesystem::path occupancy_png;
  std::string summary;  // one line for the command line: geoms, doors, signs, footprint
};

// Writes `dir`/world.xml (+ assets) and `dir`/occupancy.{png,json}. world.xml is written last.
WrittenWorld WriteWorldFolder(const worlds::BuildingModel& building, const std::filesystem::path& dir,
                              const WorldOutputOptions& options);

struct GeneratedWorld {
  worlds::GeneratedPlan plan;
  WrittenWorld world;
};

// Generates a plan and writes `out`/plan.png (what a camera sees: the snapshot in snapshot mode),
// `out`/plan_clean.png (snapshot mode only), `out`/plan_truth.json and the world folder `out`/world/.
// The world is built from the truth, never from parsing the image.
GeneratedWorld GenerateWorldFolder(const worlds::PlanGeneratorOptions& plan_options,
                                   const WorldOutputOptions& options, const std::filesystem::path& out);

}  // namespace scenarios
