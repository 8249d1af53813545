// Episode suites: many scenarios in one file, generated from stated ranges and run as a batch with
// aggregate scores (Habitat's episode datasets and CARLA's scenario runner are the anchors).
//
// A suite file is `description` plus `episodes`, each an `id` and the keys of a scenario file
// (scenario.h, LoadScenarios), so that it can be edited, shared and re-run. GenerateSuite writes one:
// floors of every corridor layout and wall style (floor i: layout double, L, T, loop by i mod 4, wall
// style solid or double by i / 4 mod 2; rooms drawn from a range), on each floor episodes from a room's
// door (or the floor's EXIT when it has one) to another room, obstacles in the way and beside it, and
// walker profiles sampled from the ranges below. Labels are read from the generated plan's truth, so
// every start and goal exists. Same options, same text.
//
// SuiteTotals: the aggregates of a batch of runs (summary.json's `totals`).
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>


namespace scenarios {

struct Range {
  double min = 0, max = 0;
};

struct SuiteGenerateOptions {
  unsigned seed = 1;
  int floors = 8;               // [1, 1000]
  int episodes_per_floor = 4;   // [1, 100]
  int rooms_min = 16, rooms_max = 40;  // even counts drawn in [rooms_min, rooms_max], within [10, 60]
  Range speed_mps{1.0, 1.4};           // walker.speed_mps, (0, 3]
  Range perception_sigma_deg{5, 15};   // walker.perception_sigma_deg, [0, 60]
  Range latency_s{0.25, 0.6};          // walker.latency_s, [0.05, 2]
  int max_obstacles = 2;               // [0, 10]: 0..max per episode, half in the way, half beside it
  double exit_start_fraction = 0.25;   // [0, 1]: episodes that start at the floor's EXIT (one EXIT only)
  double time_limit_s = 240;           // (0, 3600]
  // Throws wf::InputError naming the flag (`--floors = 0: must be in [1, 1000]`).
  void Validate() const;
};

// The suite file's text (YAML). Throws wf::InputError for invalid options, wf::EnvironmentError
// when the plan generator's fonts are missing.
std::string GenerateSuite(const SuiteGenerateOptions& options, const std::string& command_line);

// One run of a batch: its exit status and what its metrics.json says.
struct SuiteRun {
  std::string name;
  int exit_code = 0;        // 0 pass, 1 fail, 2 bad input, 3 sim broke down, 77 skipped, 128+ signal
  bool has_metrics = false;  // the fields below were read from metrics.json
  std::string outcome;
  std::vector<std::string> failed_criteria;
  bool success = false;
  double time_to_goal_s = -1;  // -1: not reached
  double spl = 0, path_length_m = 0, sim_time_s = 0, real_time_factor = 0;
  int obstacle_collisions = 0, scrapes = 0, voice_messages = 0;
};
// Reads the fields above from metrics.json, parsed or as text (missing fields keep their defaults; text
// that is not a JSON object leaves has_metrics false).
SuiteRun SuiteRunFromMetrics(const std::string& name, int exit_code, const nlohmann::json& metrics);
SuiteRun SuiteRunFromMetricsJson(const std::string& name, int exit_code, const std::string& json);

struct SuiteTotals {
  int episodes = 0, passed = 0, failed = 0, errors = 0, skipped = 0;  // errors: no verdict (2, 3, signal)
  double success_rate = 0;                   // of the episodes with metrics: reached the goal
  Range success_rate_ci95;                   // Wilson score interval
  double spl_mean = 0;
  double obstacle_collisions_per_episode = 0;
  double scrapes_per_100m = 0;               // all scrapes per 100 m of all paths walked
  double messages_per_minute = 0;            // voice messages per minute of simulated time
  double real_time_factor = 0;               // simulated over loop time, all runs together
  double sim_time_s = 0, path_length_m = 0;
  double wall_time_s = 0;                    // the batch's, set by the caller
  int jobs = 1;
  double episodes_per_core_hour = 0;         // episodes / (wall_time_s * jobs / 3600)
};

SuiteTotals Aggregate(const std::vector<SuiteRun>& runs, double wall_time_s, int jobs);
// The 95 % Wilson score interval of k successes in n trials ({0, 0} for n = 0).
Range WilsonInterval(int k, int n);
// JUnit XML (one testsuite, a testcase per run; a failed one carries its failed criteria, a run with no
// verdict an error, a skipped one <skipped/>), for CI.
std::string JunitXml(const std::string& suite_name, const std::vector<SuiteRun>& runs, double wall_time_s);

}  // namespace scenarios
