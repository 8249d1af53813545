// `wayfinder world generate`: a synthetic posted floor plan with its truth, and the MuJoCo world
// built from that truth.
#include <CLI/CLI.hpp>

#include <cstdio>

#include "scenarios/cli/command.h"
#include "scenarios/world_output.h"

namespace wfcli {
namespace {

class WorldGenerateCommand : public Command {
 public:
  void Configure(CLI::App& app) override {
    app.add_option("--seed", plan_.seed, "seed: the same seed and options give byte-identical output")
        ->required();
    app.add_option("--layout", plan_.layout, "corridor layout: double, L, T or loop")
        ->capture_default_str();
    app.add_option("--rooms", plan_.rooms, "numbered rooms on the floor, [10, 60]")->capture_default_str();
    app.add_option("--style", plan_.wall_style, "wall drawing: solid or double (hatched)")
        ->capture_default_str();
    app.add_flag("--snapshot", plan_.snapshot, "make plan.png look like a phone photo of the posted plan");
    app.add_option("--floor", plan_.floor, "floor number: labels are floor*100 + n")->capture_default_str();
    app.add_option("--scale-m-per-px", plan_.scale_m_per_px, "metres per pixel of the clean plan")
        ->capture_default_str();
    app.add_option("--texture-seed", output_.mjcf.texture_seed, "seed of the wall and floor textures")
        ->capture_default_str();
    app.add_option("--out", out_, "output folder: plan.png, plan_truth.json, world/world.xml")->required();
    app.footer("Example: wayfinder world generate --seed 7 --layout L --rooms 30 --out out/floor7");
  }

  int Run() override {
    const scenarios::GeneratedWorld g = scenarios::GenerateWorldFolder(plan_, output_, out_);
    std::printf("generated %s floor, %zu rooms, %zu doors, %zu landmarks: %s/plan.png, plan_truth.json\n%s\n",
                plan_.layout.c_str(), g.plan.truth.rooms.size(), g.plan.truth.doors.size(),
                g.plan.truth.landmarks.size(), out_.c_str(), g.world.summary.c_str());
    return 0;
  }

 private:
  worlds::PlanGeneratorOptions plan_;
  scenarios::WorldOutputOptions output_;
  std::string out_;
};

}  // namespace

WAYFINDER_COMMAND("world generate", "generate a floor plan with exact truth and its MuJoCo world",
                  WorldGenerateCommand);

}  // namespace wfcli
