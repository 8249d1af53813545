// `wayfinder plan eval`: parse plans with known truth and score the parser.
#include <CLI/CLI.hpp>

#include <cstdio>

#include "common/atomic_file.h"
#include "common/error.h"
#include "scenarios/cli/command.h"
#include "scenarios/cli/plan_cli_common.h"
#include "scenarios/plan_eval.h"

namespace wfcli {
namespace {

class PlanEvalCommand : public Command {
 public:
  void Configure(CLI::App& app) override {
    auto* cmuq = app.add_option("--cmuq", cmuq_, "folder of CMU-Q plans with navigation-graph JSON");
    auto* truth = app.add_option("--truth-dir", truth_dir_, "folder with plan.png + plan_truth.json pairs");
    cmuq->excludes(truth);
    app.add_option("--out", out_, "scores JSON to write");
    app.add_option("--seed", options_.seed, "seed of the random room pairs for routes")->capture_default_str();
    app.footer("Example: wayfinder plan eval --cmuq ../shared/data/floorplans_cmuq --out plan_eval.json");
  }

  int Run() override {
    if (cmuq_.empty() && truth_dir_.empty()) throw wf::InputError("plan eval: give --cmuq DIR or --truth-dir DIR");
    RestartWithSingleThreadOcr();
    navstack::PlanParser parser;
    const auto scores = cmuq_.empty() ? scenarios::EvaluateTruthDir(truth_dir_, parser, options_)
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
};

}  // namespace

WAYFINDER_COMMAND("plan eval", "score the plan parser against truth (CMU-Q graphs or plan_truth.json)",
                  PlanEvalCommand);

}  // namespace wfcli
