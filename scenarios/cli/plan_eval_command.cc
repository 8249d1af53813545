// `wayfinder plan eval`: parse plans with known truth and score the parser.
#include <CLI/CLI.hpp>

#include <cstdio>

#include "common/atomic_file.h"
#include "common/error.h"
#include "scenarios/cli/command.h"
#include "scenarios/plan_eval.h"

namespace wfcli {
namespace {

class PlanEvalCommand : public Command {
 public:
  void Configure(CLI::App& app) override {
    auto* cmuq = app.add_option("--cmuq", cmuq_, "folder of CMU-Q plans with navigation-graph JSON");
    auto* truth = app.add_option("--truth-dir", truth_dir_, "folder with plan.png + plan_truth.json pairs");
    auto* gen = app.add_option("--generated", generated_.count, "generate N plans in memory and score them");
    cmuq->excludes(truth);
    gen->excludes(cmuq)->excludes(truth);
    app.add_option("--first-seed,--plan-seed", generated_.first_seed, "seed of the first generated plan (default: --seed)");
    app.add_flag("--snapshot", generated_.snapshot, "generated plans as phone snapshots");
    app.add_option("--layout", generated_.layout, "generated layout: double, L, T or loop (default: cycle)");
    app.add_option("--style", generated_.wall_style, "generated wall style: solid or double (default: cycle)");
    app.add_option("--rooms", generated_.rooms, "rooms per generated plan, [10, 60]")->capture_default_str();
    app.add_option("--out", out_, "scores JSON to write");
    app.add_option("--seed", options_.seed, "seed of the random room pairs (and of the first generated plan)")
        ->capture_default_str();
    app.footer("Examples: wayfinder plan eval --cmuq ../shared/data/floorplans_cmuq --out plan_eval.json\n"
               "          wayfinder plan eval --generated 100 --seed 1 --snapshot --out snap.json");
  }

  int Run() override {
    const bool generated = generated_.count > 0 && cmuq_.empty() && truth_dir_.empty();
    if (cmuq_.empty() && truth_dir_.empty() && !generated) {
      throw wf::InputError("plan eval: give --generated N, --cmuq DIR or --truth-dir DIR");
    }
    if (generated && generated_.first_seed == 0) generated_.first_seed = options_.seed;
    if (generated) generated_.Validate();
    navstack::PlanParser parser;
    const auto scores = generated          ? scenarios::EvaluateGenerated(generated_, parser, options_)
                        : cmuq_.empty()    ? scenarios::EvaluateTruthDir(truth_dir_, parser, options_)
                                           : scenarios::EvaluateCmuq(cmuq_, parser, options_);
    std::fputs(scenarios::FormatScores(scores).c_str(), stdout);
    if (!out_.empty()) {
      wf::WriteFileAtomically(out_, scenarios::ScoresToJson(scores).dump(2) + "\n");
      std::printf("wrote %s\n", out_.c_str());
    }
    return 0;
  }

 private:
  std::string cmuq_, truth_dir_, out_;
  scenarios::PlanEvalOptions options_;
  // count 0 = "--generated not given"; first_seed 0 = "take --seed".
  scenarios::GeneratedEvalOptions generated_ = [] {
    scenarios::GeneratedEvalOptions g;
    g.count = 0;
    g.first_seed = 0;
    return g;
  }();
};

}  // namespace

WAYFINDER_COMMAND("plan eval", "score the plan parser against truth (generated plans, CMU-Q graphs or plan_truth.json)",
                  PlanEvalCommand);

}  // namespace wfcli
