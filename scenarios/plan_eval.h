// Scoring the plan parser against truth: the CMU-Q hand-made navigation graphs, or PlanTruth files
// (generated plans). Figures for reports, not pass/fail tests.
#pragma once

#include <filesystem>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "navstack/plan_parser.h"
#include "worlds/plan_truth.h"

namespace scenarios {

struct PlanScore {
  std::string name;
  int truth_rooms = 0;
  int found_rooms = 0;        // detected with the right text at the right place
  int detected_rooms = 0;     // all rooms the parser reported
  int truth_doors = 0;        // truth rooms that have a door
  int associated_doors = 0;   // of those, our door of that room lies on the truth door
  std::vector<double> anchor_error_m;  // per associated door, when the truth has anchors and a scale
  int routes = 0;             // random room pairs tried (truth-dir only)
  int routes_agree = 0;       // same rooms passed and length within 5 %
  double parse_ms = 0.0;
  std::vector<std::string> missed;  // truth labels not found
  std::vector<std::string> wrong;   // detected labels not in the truth
};

struct PlanEvalOptions {
  double label_tolerance_px = 120.0;  // CMU-Q graphs are hand-placed: generous, after offset removal
  double door_tolerance_px = 60.0;
  int route_pairs = 10;
  unsigned seed = 1;
};

// `dir` holds NAME.json navigation graphs ({nodes [{id,name,x,y}], edges, scale}) beside
// NAME-labelled.png. Room nodes (names of 3-5 digits) are matched by label and position after removing
// the median offset between the graph and the parse (the graphs were placed by hand with a shift);
// door nodes (ROOM_door, ROOM_door_2) by position. Throws wf::InputError for a missing or malformed dir.
std::vector<PlanScore> EvaluateCmuq(const std::filesystem::path& dir, navstack::PlanParser& parser,
                                    const PlanEvalOptions& options = {});

// Plans made in memory by worlds::GeneratePlan with seeds first_seed .. first_seed + count - 1; layouts
// cycle double, L, T, loop and wall styles solid, double (every 4 plans) unless fixed here.
struct GeneratedEvalOptions {
  int count = 10;
  unsigned first_seed = 1;
  bool snapshot = false;
  std::string layout;      // empty = cycle
  std::string wall_style;  // empty = cycle
  int rooms = 20;
  void Validate() const;   // throws wf::InputError naming the option
};

// Parse each generated image and score it against its exact truth (snapshots: truth mapped through
// H_snapshot_plan; anchor errors and route lengths measured back in clean-plan pixels). Nothing is
// written to disk. Throws wf::InputError for bad options.
std::vector<PlanScore> EvaluateGenerated(const GeneratedEvalOptions& generated, navstack::PlanParser& parser,
                                         const PlanEvalOptions& options = {});

// The truth's corridor graph as a schema (clean-plan pixels): hallway nodes and edges as given, and per
// room with a door a room node and a door node joined to the room's anchor node. Routes on it are the
// reference the parser's routes are compared with.
navstack::Schema TruthSchema(const worlds::PlanTruth& truth);

// One parse scored against one truth (the shared core of EvaluateGenerated and EvaluateTruthDir).
// `rng` picks the route pairs.
PlanScore ScoreAgainstTruth(const std::string& name, const worlds::PlanTruth& truth,
                            const navstack::PlanParse& parse, const PlanEvalOptions& options, std::mt19937& rng);

// Every folder under `dir` (itself included) holding plan.png and plan_truth.json.
std::vector<PlanScore> EvaluateTruthDir(const std::filesystem::path& dir, navstack::PlanParser& parser,
                                        const PlanEvalOptions& options = {});


std::string FormatScores(const std::vector<PlanScore>& scores);
nlohmann::json ScoresToJson(const std::vector<PlanScore>& scores);

}  // namespace scenarios
