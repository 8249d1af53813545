// `wayfinder world build`: a floor plan (generated with its truth, or a real image with
// navigation-graph annotations and a scale) becomes a MuJoCo world folder.
#include <CLI/CLI.hpp>

#include <cmath>
#include <cstdio>
#include <sstream>

#include <opencv2/imgcodecs.hpp>

#include "common/error.h"
#include "scenarios/cli/command.h"
#include "scenarios/world_output.h"
#include "worlds/annotations.h"
#include "worlds/building.h"
#include "worlds/mjcf_writer.h"
#include "worlds/occupancy_grid.h"
#include "worlds/plan_truth.h"

namespace wfcli {
namespace {

class WorldBuildCommand : public Command {
 public:
  void Configure(CLI::App& app) override {
    app.add_option("--plan", plan_, "floor-plan image (PNG, JPEG)")->required();
    auto* truth = app.add_option("--truth", truth_, "plan_truth.json of a generated plan");
    auto* ann = app.add_option("--annotations", annotations_,
                               "navigation-graph JSON of a real plan ({nodes:[{id,name,x,y}],edges})");
    truth->excludes(ann);
    app.add_option("--scale-m-per-px", scale_, "metres per pixel of a real plan (with --annotations)");
    app.add_option("--out", out_, "output folder: world.xml and assets, occupancy.{png,json}")->required();
    app.add_option("--occupancy-resolution-m", grid_.resolution_m, "occupancy grid cell size, metres")
        ->capture_default_str();
    app.add_flag("--no-ceiling", no_ceiling_, "leave the ceiling out (for views from above)");
    app.add_option("--mesh", meshes_,
                   "furniture mesh FILE,x,y[,yaw_deg[,scale]] (OBJ, PLY, glTF, STL; repeatable)");
    app.add_option("--texture-seed", mjcf_.texture_seed, "seed of the wall and floor textures")
        ->capture_default_str();
    app.footer(
        "Example: wayfinder world build --plan ../shared/data/floorplans_cmuq/CS-corridor-labelled.png "
        "--annotations ../shared/data/floorplans_cmuq/CS-Corridor.json --scale-m-per-px 0.016 --out out/cs");
  }

  int Run() override {
    mjcf_.ceiling = !no_ceiling_;
    mjcf_.Validate();
    grid_.Validate();
    if (truth_.empty() && annotations_.empty()) {
      throw wf::InputError("world build: give --truth plan_truth.json, or --annotations graph.json with "
                           "--scale-m-per-px");
    }
    worlds::BuildingOptions options;
    for (const std::string& spec : meshes_) options.obstacles.push_back(ParseMesh(spec));
    std::optional<worlds::BuildingModel> building;
    if (!truth_.empty()) {
      const worlds::PlanTruth truth = worlds::ReadPlanTruth(truth_);
      const cv::Mat plan = cv::imread(plan_, cv::IMREAD_UNCHANGED);
      if (plan.empty()) throw wf::InputError(plan_ + ": not an image OpenCV can read (PNG, JPEG, ...)");
      if (plan.cols != truth.image_width || plan.rows != truth.image_height) {
        throw wf::InputError(plan_ + ": image is " + std::to_string(plan.cols) + "x" + std::to_string(plan.rows) +
                             " but " + truth_ + " describes " + std::to_string(truth.image_width) + "x" +
                             std::to_string(truth.image_height));
      }
      building = worlds::BuildingModel::FromTruth(truth, options);
    } else {
      if (scale_ == 0.0) {
        throw wf::InputError("--scale-m-per-px: missing; a real plan needs its scale in metres per pixel "
                             "(e.g. 0.016 for CS-corridor-labelled.png)");
      }
      if (!(scale_ > 0.0 && scale_ <= 1.0)) {
        throw wf::InputError("--scale-m-per-px = " + std::to_string(scale_) + ": must be in (0, 1] metres per pixel");
      }
      // Read strictly before the image: a bad graph is reported whatever the plan; what it says is
      // printed, since edges decide which room each door serves.
      const worlds::PlanAnnotations annotations = worlds::ReadPlanAnnotations(annotations_);
      building = worlds::BuildingModel::FromPlanImage(plan_, annotations, scale_, options);
      std::printf("%s\n", worlds::AnnotationsSummary(annotations).c_str());
    }
    scenarios::WorldOutputOptions output;
    output.mjcf = mjcf_;
    output.occupancy = grid_;
    std::printf("%s\n", scenarios::WriteWorldFolder(*building, out_, output).summary.c_str());
    return 0;
  }

 private:
  static worlds::ObstacleSpec ParseMesh(const std::string& spec) {
    std::vector<std::string> f;
    std::stringstream in(spec);
    for (std::string item; std::getline(in, item, ',');) f.push_back(item);
    worlds::ObstacleSpec o;
    o.shape = worlds::ObstacleSpec::Shape::kMesh;
    // Whole fields only ("2x" is not 2), and finite: stod reads "nan" and "inf".
    const auto number = [](const std::string& text) {
      size_t used = 0;
      const double v = std::stod(text, &used);
      if (used != text.size() || !std::isfinite(v)) throw std::invalid_argument(text);
      return v;
    };
    try {
      if (f.size() < 3 || f.size() > 5 || f[0].empty()) throw std::invalid_argument(spec);
      o.mesh_file = f[0];
      o.xy_m = {number(f[1]), number(f[2])};
      if (f.size() > 3) o.yaw_rad = number(f[3]) * M_PI / 180.0;
      if (f.size() > 4) o.mesh_scale = number(f[4]);
    } catch (const std::exception&) {
      throw wf::InputError("--mesh = \"" + spec + "\": expected FILE,x,y[,yaw_deg[,scale]] (finite metres, degrees)");
    }
    if (!(o.mesh_scale > 0.0)) {
      throw wf::InputError("--mesh = \"" + spec + "\": scale " + std::to_string(o.mesh_scale) + " must be > 0");
    }
    return o;
  }

  std::vector<std::string> meshes_;
  std::string plan_, truth_, annotations_, out_;
  double scale_ = 0.0;
  bool no_ceiling_ = false;
  worlds::MjcfOptions mjcf_;
  worlds::OccupancyGridOptions grid_;
};

}  // namespace

WAYFINDER_COMMAND_GROUP("world", "floor plans and MuJoCo worlds");
WAYFINDER_COMMAND("world build", "build a MuJoCo world from a floor plan (truth or image + annotations)",
                  WorldBuildCommand);

}  // namespace wfcli
