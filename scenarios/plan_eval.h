// Scoring the plan parser against truth: the CMU-Q hand-made navigation graphs, or PlanTruth files
// (generated plans). Figures for reports, not pass/fail tests.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "navstack/plan_parser.h"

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

// Every folder under `dir` (itself included) holding plan.png and plan_truth.json.
std::vector<PlanScore> EvaluateTruthDir(const std::filesystem::path& dir, navstack::PlanParser& parser,
                                        const PlanEvalOptions& options = {});


std::string FormatScores(const std::vector<PlanScore>& scores);
nlohmann::json ScoresToJson(const std::vector<PlanScore>& scores);

}  // namespace scenarios
