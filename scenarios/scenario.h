// A scenario: one closed-loop run described in a YAML file (scenarios/*.yaml), loaded strictly:
// unknown keys, wrong types and out-of-range values are wf::InputError naming the file and the key.
// Immutable after load.
//
// world:        generate: {seed, layout, rooms, style, snapshot, scale_m_per_px, symmetric,
//               blank_corridor_m, seal_doors: [label], plan_walls_over_doors: [label]}
//               (seal_doors: the door is walled up on the plan and in the world; plan_walls_over_doors:
//               on the plan the stack parses only, the world keeps the door: a wrong plan)
//               or plan: PNG, annotations: JSON, scale_m_per_px (paths relative to the YAML file;
//               "${shared}" expands to the repository's ../shared)
// start:        label: EXIT | room label   or   x, y (metres), heading_deg
// goal:         a room label
// obstacles:    items: [{shape: box|cylinder|mesh, x, y | route_fraction, offset_m, yaw_deg,
//               size_m: [x,y,z] | radius_m, height_m | mesh: FILE (any format assimp reads), mesh_scale}],
//               random: {count, seed, radius_m}
// walker:       speed_mps, perception_sigma_deg, latency_s, latency_jitter_s, miss_probability, cane,
//               turn_rate_deg_s (on the spot)
// belt:         policy: nearest|funnelled, deadband_deg, min_on_time_s, update_rate_hz, hysteresis_deg,
//               smoothing_s, proportional_intensity
// sensors:      width, height, rate_hz, model: ideal | kinect_v1, near_mode (kinect_v1 only),
//               head_camera: on | off (default on: near a door goal the stack asks for head-camera RGB
//               frames, 640x480, and reads the door's sign; navstack/door_sign.h)
// localization: full (default: visual odometry from the true start pose, corrected by matching the waist
//   depth against the parsed plan and by the door signs the head camera reads, placed by the parsed
//   plan; needs head_camera on) | vo+plan (without the signs) | vo (visual odometry alone) | oracle
//   (the sim's true pose: guidance-isolation tests only, which say so)
// time_limit_s, seed, expect: arrive | no_route
// faults:       [{kind: kidnap, at_s, to: {x, y}} (the walker is moved there, heading kept, the stack
//               not told) | {kind: blackout, at_s, duration_s} (waist and head cameras see nothing:
//               black images, no depth)]; metrics.json's localization.recoveries says how long and
//               how far the walker went until the pose was back within 0.5 m
// save_frames:  off (false) | png (true: frames/NNNNNN_rgb.png, _depth.png in mm) | tum (a TUM RGB-D log
//               in tum/, with the camera's true poses as groundtruth.txt) | fakenect (a fakenect dump in
//               fakenect/, replayable through libfreenect)
// pass:         goal_radius_m, max_obstacle_collisions, max_scrapes_per_100m, max_time_s, min_clearance_m,
//               max_recovery_s, max_recovery_m, max_confident_wrong_s (sim/contacts.h counts contacts)
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace scenarios {

struct ScenarioObstacle {
  std::string shape = "cylinder";        // box | cylinder | mesh
  std::optional<Eigen::Vector2d> xy_m;   // explicit world position, or
  double route_fraction = 0.5;           // [0, 1]: along the true shortest corridor path start->goal
  double offset_m = 0.0;                 // to the left of that path
  double yaw_deg = 0.0;
  Eigen::Vector3d size_m{0.5, 0.5, 0.9};  // box: full sizes
  double radius_m = 0.3;                  // cylinder
  double height_m = 1.0;
  std::filesystem::path mesh;  // mesh: the file, resolved against the YAML's folder
  double mesh_scale = 1.0;     // mesh units to metres
};

// A fault the run injects, unknown to the stack (issue #13's fail-safe).
struct ScenarioFault {
  std::string kind;       // kidnap (the walker is moved) | blackout (the cameras see nothing)
  double at_s = 0;        // sim time it happens ...
  std::optional<double> after_m;  // ... or (kidnap) once the walker has walked this far from the start
  double duration_s = 0;  // blackout: how long
  Eigen::Vector2d to_m = Eigen::Vector2d::Zero();  // kidnap: where the walker is put (heading kept)
};

struct Scenario {
  std::filesystem::path file;
  std::string name;  // the file's stem
  // World.
  bool generate = true;
  unsigned world_seed = 1;
  std::string layout = "double";
  int rooms = 20;
  std::string style = "solid";
  bool snapshot = false;
  double scale_m_per_px = 0.05;
  bool symmetric = false;         // double layout: the two sides mirror each other under a half turn
  double blank_corridor_m = 0.0;  // double layout: a doorless corridor stretch this long (0: none)
  std::vector<std::string> seal_doors;             // walled up on the plan and in the world
  std::vector<std::string> plan_walls_over_doors;  // walled up on the plan only (a wrong plan)
  std::filesystem::path plan_image, annotations;
  // Route.
  std::string start_label;                 // empty with start_xy
  std::optional<Eigen::Vector2d> start_xy_m;
  double start_heading_deg = 0.0;
  std::string goal;
  // Obstacles.
  std::vector<ScenarioObstacle> obstacles;
  int random_obstacles = 0;
  unsigned random_obstacle_seed = 1;
  double random_obstacle_radius_m = 0.3;
  // Walker.
  double speed_mps = 1.2;
  double perception_sigma_deg = 10.0;
  double latency_s = 0.4;
  double latency_jitter_s = 0.05;
  double miss_probability = 0.1;
  bool cane = false;
  double turn_rate_deg_s = 90.0;  // the fastest turn on the spot
  // Belt.
  std::string belt_policy = "nearest";
  double deadband_deg = 10.0, min_on_time_s = 0.3, update_rate_hz = 5.0, hysteresis_deg = 5.0,
         smoothing_s = 0.15;
  bool proportional_intensity = false;
  // Sensors.
  int width = 320, height = 240;
  double rate_hz = 30.0;
  std::string sensor_model = "ideal";  // ideal (the renderer's exact depth) | kinect_v1 (sensors::KinectModel)
  bool near_mode = false;              // kinect_v1: readings from 0.5 m instead of 0.8 m
  bool head_camera = true;             // render the head camera when the stack asks (door signs)
  std::string localization = "full";
  double time_limit_s = 120.0;
  unsigned seed = 1;
  std::string save_frames = "off";  // off | png | tum | fakenect
  std::vector<ScenarioFault> faults;  // by time
  std::string expect = "arrive";  // arrive | no_route
  // Pass criteria.
  double goal_radius_m = 1.0;
  int max_obstacle_collisions = 0;    // obstacle collisions (sim/contacts.h)
  double max_scrapes_per_100m = 2.0;  // wall and door-jamb scrapes per 100 m walked
  std::optional<double> max_time_s;       // none: time_limit_s
  std::optional<double> min_clearance_m;  // none: not checked
  // Faults: every fault recovered from within this long / this far walked after it (none: not
  // checked); at most this much confident wrong guidance (none: not checked).
  std::optional<double> max_recovery_s, max_recovery_m, max_confident_wrong_s;
  bool needs_shared_data = false;  // the world names ${shared}
  bool episode = false;            // an episode of a suite file (its name is the episode's id)
};

// Throws wf::InputError: missing file, invalid YAML (with line), unknown key, wrong type or value.
Scenario LoadScenario(const std::filesystem::path& file);
// The same from the file's text; `file` names it in messages and anchors relative paths.
Scenario ParseScenario(const std::string& text, const std::filesystem::path& file);
// A scenario file (one scenario, named by the file's stem) or a suite file: `description` and
// `episodes`, a list of scenarios each with an `id` (1-64 of [A-Za-z0-9_.-], unique in the file) and
// the same keys as a scenario file, named by their ids; messages name the episode
// ("suite.yaml: episode f03_e1: walker.latency_s = 9: ..."). Relative paths resolve against the file's
// folder. Throws wf::InputError as LoadScenario does.
std::vector<Scenario> LoadScenarios(const std::filesystem::path& file);
std::vector<Scenario> ParseScenarios(const std::string& text, const std::filesystem::path& file);
// The repository's shared data folder (../shared next to the source tree), for ${shared}.
std::filesystem::path SharedDir();

}  // namespace scenarios
