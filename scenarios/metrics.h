// What a run measured, written as metrics.json. Definitions:
//  - success: the walker ended within pass.goal_radius_m of the goal (inside the goal room);
//  - passed: the scenario's pass criteria hold (success, or the expected "no route" outcome; contacts,
//    time, clearance within their limits; the run completed); `criteria` lists each with its expected and
//    actual value;
//  - contacts: events as sim/contacts.h merges them (one until the body has been free of that kind of
//    contact for 0.5 s): obstacle collisions, and wall or door-jamb scrapes, also per 100 m walked;
//  - spl: success weighted by optimal over actual path length, S * l / max(p, l) (Anderson et al. 2018,
//    as Habitat computes it), l the shortest collision-free path (occupancy grid, 8-connected, body
//    radius inflated) from the start to the goal point;
//  - min_clearance_m: smallest distance from the body's surface to any wall or obstacle cell;
//  - route distance: distance of the body centre from the planned route polyline (the start point, then
//    the instant goals, in the world through the registration), per frame;
//  - localisation error: per frame |estimated - true| position and |heading error|, mean / std
//    (population) / max over frames, as in the paper's Table I (zero for oracle).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace scenarios {

struct StageTimes {
  double render_s = 0, localization_s = 0, perception_s = 0, prediction_s = 0, guidance_s = 0, physics_s = 0,
         other_s = 0;
  double head_camera_s = 0;   // rendering the head camera's frames the stack asked for (door signs)
  double sign_reading_s = 0;  // finding and reading sign plates in them (navstack::DoorSignReader)
};

// How the localisation came back after a scenario fault: from the fault's end (a kidnap's moment, a
// blackout's last dark frame) until the position error is within 0.5 m and stays there for 1 s.
struct Recovery {
  std::string kind;  // kidnap | blackout | start (finding the walker from the start label)
  double at_s = 0, end_s = 0;
  bool recovered = false;
  double seconds = 0, metres = 0;  // from the end to the recovery: sim time, and distance walked
  // While the run goes: since when the error is within bounds, the distance walked then and at the end.
  double good_since_s = -1, good_walked_m = 0, end_walked_m = -1;
};

// One contact event (sim::ContactEvent, in plain numbers).
struct Contact {
  std::string kind;  // obstacle | scrape
  std::string geom;
  double at_s = 0, end_s = 0, x_m = 0, y_m = 0;
  double depth_m = 0, speed_mps = 0;  // deepest penetration, fastest speed into the surface
};

// One pass criterion: what the scenario asked for and what the run did, in words a reader can check.
struct Criterion {
  std::string name;      // the scenario key (pass.max_obstacle_collisions, ...) or goal | completed | no_route
  std::string expected;  // e.g. "<= 0"
  std::string actual;    // e.g. "1"
  bool passed = false;
};

struct Metrics {
  std::string scenario;
  std::string outcome;  // arrived, no_route, label_not_parsed, cannot_continue, time_limit, interrupted
  bool success = false;
  bool passed = false;
  bool completed = false;
  std::vector<std::string> failed_criteria;  // what failed, one line each
  std::vector<Criterion> criteria;           // every criterion checked, failed or not
  double time_to_goal_s = -1;  // -1 when not reached
  double sim_time_s = 0;
  double path_length_m = 0;
  double optimal_length_m = 0;
  double spl = 0;
  int obstacle_collisions = 0, scrapes = 0;
  double scrapes_per_100m = 0;
  std::vector<Contact> contacts;  // by start time
  double min_clearance_m = 0;
  double route_distance_mean_m = 0, route_distance_max_m = 0;
  double final_goal_distance_m = 0;
  double loc_error_mean_m = 0, loc_error_std_m = 0, loc_error_max_m = 0;
  double loc_heading_error_mean_deg = 0, loc_heading_error_std_deg = 0, loc_heading_error_max_deg = 0;
  std::string localization_mode = "oracle";
  std::string registration;
  // Modes vo+plan and full: plan matches tried and accepted (tracking, global); mode full: door signs
  // read in head frames (sightings), those that fixed the pose, those that disagreed with it.
  long plan_matches = 0, plan_matches_accepted = 0, global_matches = 0, global_matches_accepted = 0;
  long sign_sightings = 0, sign_fixes = 0, sign_disagreements = 0;
  // The fail-safe: seconds the walker was held with the stop pattern because the pose was not sure;
  // seconds of confident wrong guidance (a cue, while the stack was sure of the pose, more than 45
  // degrees off the one its guidance would give from the true pose); recoveries from the faults; the
  // largest position error outside their recoveries.
  double uncertain_s = 0, confident_wrong_guidance_s = 0, loc_error_outside_recovery_max_m = 0;
  std::vector<Recovery> recoveries;
  long belt_cue_changes = 0;
  int voice_messages = 0;
  int instant_goals = 0;
  int frames = 0;
  double wall_time_s = 0;
  double real_time_factor = 0;
  StageTimes stages;
  int width = 0, height = 0;
  double rate_hz = 0;
  std::string sensor_model = "ideal";  // ideal | kinect_v1
  std::string recording;               // off | png | tum | fakenect: the waist stream as the stack saw it
  unsigned seed = 0;
  // Door signs (navstack/door_sign.h): head frames rendered when the stack asked; door goals met on
  // the route; doors with a verdict (a head frame was taken); doors whose sign read the goal's room;
  // doors whose sign read another room (spoken as a warning); plates read near the door, all frames.
  bool head_camera = false;
  int head_width = 0, head_height = 0;
  int head_frames = 0, doors_met = 0, doors_checked = 0, doors_matched = 0, door_sign_mismatches = 0,
      door_signs_read = 0;
};

struct MeanStdMax {
  double mean = 0, std = 0, max = 0;
};
MeanStdMax Summarise(const std::vector<double>& values);

std::string MetricsToJson(const Metrics& m);
// Atomic.
void WriteMetrics(const std::filesystem::path& path, const Metrics& m);

}  // namespace scenarios
