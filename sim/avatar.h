// The simulated walker: a body in a MuJoCo world that feels the belt and walks by the Fajen-Warren
// model.
//
// Body: a capsule (radius 0.25 m, 1.7 m tall, 2 cm above the floor so that it never touches it) on
// two horizontal slide joints and a yaw hinge, its geom in group 3 so that cameras (which draw groups
// 0-2, see rgbd_renderer.h) do not see it. It is driven kinematically: each physics step the
// locomotion model's velocity is written to the joints' qvel and yaw to qpos, and MuJoCo's contact
// solver stops the capsule at walls; the locomotion then continues from where the body really is.
// Every touch of another geom is recorded with its time, place, depth and speed (sim/contacts.h turns
// touches into the contact events the walker lives: obstacle collisions and wall scrapes).
//
// Cameras (MJCF names `<name>_head` and `<name>_waist`): the head camera at 1.6 m looking ahead,
// bobbing with the gait (a slide joint of the `<name>_head` body driven kinematically); the waist
// RGB-D camera at 1.0 m pitched down. Kinect v1 is 640x480 with a nominal 57 x 43 degree field of
// view; MuJoCo cameras and our renderer use square pixels and a vertical fov, so the cameras take the
// vertical 43 degrees and the horizontal fov follows from the aspect: 2 atan(tan(21.5 deg) * 4 / 3)
// = 55.5 degrees (see HorizontalFovDeg). Render them at camera_width x camera_height.
//
// Frames: world x, y horizontal, z up; heading counter-clockwise from +x. Camera poses are OpenCV
// frames (x right, y down, z forward) in the world, as RgbdFrame expects.
#pragma once

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Geometry>
#include <mujoco/mujoco.h>

#include "belt_model/belt_geometry.h"
#include "belt_model/cue_perception.h"
#include "navstack/fajen_warren.h"
#include "sim/contacts.h"
#include "sim/mujoco_model.h"

namespace sim {

struct AvatarOptions {
  std::string name = "avatar";  // prefix of every MJCF name the avatar adds; [a-z_]+
  double radius_m = 0.25;       // [0.1, 0.5]
  double height_m = 1.7;        // [1.0, 2.2]
  double mass_kg = 70.0;        // (0, 300]
  double head_camera_height_m = 1.6;     // (0, height_m]
  double waist_camera_height_m = 1.0;    // (0, height_m]
  double waist_camera_pitch_deg = 20.0;  // [0, 90]: down from horizontal
  double camera_fovy_deg = 43.0;         // (1, 170): vertical field of view of both cameras
  int camera_width = 640;                // pixels, for the renderer
  int camera_height = 480;
  double head_bob_m = 0.02;              // [0, 0.1]: amplitude of the head's vertical gait bob
  double step_frequency_hz = 1.8;        // (0, 5]: steps per second at the person's walking speed
  double cane_period_s = 0.1;            // (0, 1]: how often the cane sweeps (if the user has one)
  double cane_height_m = 0.25;           // (0, height_m]: height of the cane's probe rays
  // Throws wf::InputError naming the field, e.g. `avatar.radius_m = 0: must be in [0.1, 0.5]`.
  void Validate() const;
};

// Horizontal fov (degrees) of a square-pixel camera with vertical fov `fovy_deg` at width x height.
double HorizontalFovDeg(double fovy_deg, int width, int height);

// The MJCF <body> of the avatar (to place inside <worldbody>).
std::string AvatarMjcf(const AvatarOptions& options);
// `world_mjcf` with the avatar inserted before its last </worldbody>. Throws wf::InputError when the
// text has no </worldbody> or the options are invalid.
std::string InjectAvatar(std::string_view world_mjcf, const AvatarOptions& options);
// Loads a world file with the avatar in it (assets resolve against the file's folder).
MjModelPtr LoadWorldWithAvatar(const std::filesystem::path& world_file, const AvatarOptions& options);

// Ground truth of the walker at one instant.
struct AvatarPose {
  std::chrono::nanoseconds time{0};
  Eigen::Vector2d position_m = Eigen::Vector2d::Zero();
  double heading_rad = 0.0;
  double speed_mps = 0.0;
  Eigen::Isometry3d T_world_head_camera = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d T_world_waist_camera = Eigen::Isometry3d::Identity();
};

// Simulated time stopped advancing: MuJoCo reset its state (a non-finite or exploding position,
// velocity or acceleration) or the step made no progress. What was wrong is in what().
class SimulationStalled : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class Avatar {
 public:
  struct Start {
    Eigen::Vector2d position_m = Eigen::Vector2d::Zero();
    double heading_rad = 0.0;
  };

  // `model` must contain the avatar built with the same options (InjectAvatar) and must outlive
  // this; `data` is the run's state, which this avatar steps. The model's timestep must be at most
  // 0.01 s (the locomotion integrates at the physics step). The walking speed is the profile's.
  // Throws wf::InputError for invalid options or a model without the avatar.
  Avatar(const mjModel& model, mjData& data, const AvatarOptions& options,
         const belt_model::BeltGeometry& geometry, const belt_model::UserProfile& profile,
         std::uint32_t seed, const Start& start, navstack::FajenWarrenOptions locomotion = {});

  // One physics step (mj_step) with the locomotion and cue perception before it and contact
  // detection after it.
  void Step();
  // Steps until `duration` of sim time has passed. Throws SimulationStalled when a step does not
  // advance sim time (instead of stepping forever).
  void Advance(std::chrono::nanoseconds duration);
  // Puts the walker at `position_m`, heading kept, at rest (a kidnap: the stack is not told).
  // Throws wf::InputError for a non-finite position.
  void MoveTo(const Eigen::Vector2d& position_m);

  AvatarPose pose() const;
  std::chrono::nanoseconds time() const;
  // Every touch so far, by start; a touch still going on ends at the last step.
  const std::vector<Touch>& touches() const { return touches_; }
  bool in_contact() const { return in_contact_; }

  belt_model::CuePerception& perception() { return perception_; }
  const belt_model::CuePerception& perception() const { return perception_; }
  const belt_model::BeltGeometry& geometry() const { return geometry_; }
  const navstack::FajenWarrenModel& locomotion() const { return locomotion_; }
  const AvatarOptions& options() const { return options_; }
  int head_camera_id() const { return head_camera_; }
  int waist_camera_id() const { return waist_camera_; }

 private:
  void SenseWithCane(const Eigen::Vector2d& position_m, double heading_rad);

  const mjModel& model_;
  mjData& data_;
  AvatarOptions options_;
  const belt_model::BeltGeometry& geometry_;
  belt_model::CuePerception perception_;
  navstack::FajenWarrenModel locomotion_;
  navstack::WalkerState state_;
  int body_ = -1, geom_ = -1, head_camera_ = -1, waist_camera_ = -1;
  int qpos_x_ = -1, qpos_y_ = -1, qpos_yaw_ = -1, qpos_bob_ = -1;
  int dof_x_ = -1, dof_y_ = -1, dof_yaw_ = -1, dof_bob_ = -1;
  double gait_phase_rad_ = 0.0;
  double next_cane_s_ = 0.0;
  bool in_contact_ = false;
  std::vector<Touch> touches_;
  std::vector<std::pair<int, size_t>> open_touches_;  // geom id, index in touches_: touched at the last step
};

}  // namespace sim
