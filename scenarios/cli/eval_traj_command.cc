// `wayfinder eval traj`: ATE and RPE of an estimated trajectory against ground truth (TUM definitions).
#include <CLI/CLI.hpp>

#include <cstdio>

#include <nlohmann/json.hpp>

#include "common/atomic_file.h"
#include "common/error.h"
#include "scenarios/cli/command.h"
#include "scenarios/trajectory_eval.h"

namespace wfcli {
namespace {

nlohmann::json StatsJson(const scenarios::ErrorStats& s) {
  return {{"count", s.count}, {"rmse", s.rmse}, {"mean", s.mean}, {"median", s.median},
          {"std", s.std},     {"min", s.min},   {"max", s.max}};
}

class EvalTrajCommand : public Command {
 public:
  void Configure(CLI::App& app) override {
    app.add_option("--gt", gt_, "ground truth, TUM format (timestamp tx ty tz qx qy qz qw)")
        ->required();
    app.add_option("--est", est_, "estimate, TUM format")->required();
    app.add_option("--delta", options_.delta_s, "RPE time delta, seconds, (0, 86400]")->capture_default_str();
    app.add_option("--max-dt", options_.max_dt_s,
                   "association window, seconds, (0, 1]: ATE pairs estimate and ground-truth poses this "
                   "close; RPE pairs poses delta apart to within it")
        ->capture_default_str();
    app.add_option("--out", out_, "write the results as JSON to this file");
    app.footer("Example: wayfinder eval traj --gt groundtruth.txt --est estimate.txt --out ate.json");
  }

  int Run() override {
    options_.Validate({{"delta_s", "--delta"}, {"max_dt_s", "--max-dt"}});
    const sensors::Trajectory gt = sensors::ReadTumTrajectory(gt_);
    const sensors::Trajectory est = sensors::ReadTumTrajectory(est_);
    const scenarios::TrajectoryEvalResult r = scenarios::EvaluateTrajectory(gt, est, options_);
    std::printf("poses: ground truth %zu, estimate %zu, matched %zu (max dt %.3f s)\n", r.gt_poses,
                r.est_poses, r.matched, options_.max_dt_s);
    std::printf("%-22s %7s %9s %9s %9s %9s %9s\n", "metric", "count", "rmse", "mean", "median",
                "std", "max");
    auto row = [](const char* name, const scenarios::ErrorStats& s) {
      std::printf("%-22s %7zu %9.4f %9.4f %9.4f %9.4f %9.4f\n", name, s.count, s.rmse, s.mean,
                  s.median, s.std, s.max);
    };
    row("ATE (m)", r.ate_m);
    row("RPE trans (m)", r.rpe_trans_m);
    row("RPE rot (deg)", r.rpe_rot_deg);
    if (!out_.empty()) {
      nlohmann::json T = nlohmann::json::array();
      for (int i = 0; i < 4; ++i) {
        T.push_back({r.T_gt_est.matrix()(i, 0), r.T_gt_est.matrix()(i, 1),
                     r.T_gt_est.matrix()(i, 2), r.T_gt_est.matrix()(i, 3)});
      }
      const nlohmann::json j = {{"gt", gt_},
                                {"est", est_},
                                {"gt_poses", r.gt_poses},
                                {"est_poses", r.est_poses},
                                {"matched", r.matched},
                                {"max_dt_s", options_.max_dt_s},
                                {"delta_s", options_.delta_s},
                                {"ate_m", StatsJson(r.ate_m)},
                                {"rpe_trans_m", StatsJson(r.rpe_trans_m)},
                                {"rpe_rot_deg", StatsJson(r.rpe_rot_deg)},
                                {"T_gt_est", T}};
      wf::WriteFileAtomically(out_, j.dump(2) + "\n");
      std::printf("wrote %s\n", out_.c_str());
    }
    return 0;
  }

 private:
  std::string gt_, est_, out_;
  scenarios::TrajectoryEvalOptions options_;
};

}  // namespace

WAYFINDER_COMMAND_GROUP("eval", "evaluate results against ground truth");
WAYFINDER_COMMAND("eval traj", "absolute and relative trajectory error (TUM RGB-D definitions)",
                  EvalTrajCommand);

}  // namespace wfcli
