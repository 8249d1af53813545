// Door signs as landmarks (issue #13, section 2): a room number read on a sign plate in the head
// camera places the walker next to that room's door on the parsed plan.
//
// The map. Each room of the parsed schema with a door (SchemaRoom::door_px) is one landmark: its
// door's centre and the direction of its wall (square to the line from the door to the room's
// entry node on the hallway; unknown without an entry). Sign positions come from the parsed schema,
// never from the world: a sign hangs beside its door, `side_offset_m` along the wall on one side
// (the latch side by the usual rule, but the parse does not say which side that is), so each
// landmark is two candidate places, each with an isotropic spread of `offset_sd_m`.
//
// The sighting. A plate read in the head frame (navstack::SignReading) is ranged by its known height
// (`plate_height_m` over its height in pixels, times fy) and given a bearing by its centre column; its
// centre's height above the floor comes from its centre row and the range (the head camera looks
// level at `camera_height_m`). Lines of text with no plate around them have no height to range by
// and are not sightings.
//
// The fix. An iterated extended Kalman update of the body pose (x, y, heading, world plane) by the
// sighting's range and bearing, as seen from the head camera (`head_offset_m` ahead of the body's
// centre, looking along the heading):
//  - measurement noise: range sd = range * hypot(pixel_sd_px / plate height px, plate_size_sd),
//    bearing sd = pixel_sd_px / fx plus bearing_floor_sd_rad; the candidate place's spread joins it
//    through the measurement's Jacobian in the landmark;
//  - every candidate place whose text equals the reading (case ignored) is fitted; the one with the
//    least chi-square (of the innovation at the converged pose, 2 dof) is taken when it is within
//    `gate_chi2`. A candidate within the gate and within `side_margin_chi2` of the best is as
//    likely: another door of that name makes the sighting ambiguous (no fix); the other side of the
//    same door leaves the side open, and the fit is made at the door's centre with the offset added
//    to the spread along the wall (the fix says where across the corridor and roughly how far down
//    it, not which side);
//  - a best candidate outside the gate "disagrees": no fix (the caller widens its uncertainty, as
//    for a disagreeing plan match), since a lasting disagreement means the pose is wrong, not the sign.
// Deterministic; no state.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "navstack/door_sign.h"
#include "navstack/navigator.h"
#include "navstack/schema.h"
#include "sensors/camera_intrinsics.h"

namespace navstack {

struct SignLandmark {
  std::string text;                                   // the room's label, as the schema has it
  Eigen::Vector2d door_m = Eigen::Vector2d::Zero();   // the door's centre, world plane
  Eigen::Vector2d along = Eigen::Vector2d::Zero();    // unit, along the door's wall; zero: unknown
};

struct SignLandmarkOptions {
  double side_offset_m = 0.75;   // [0, 3]: a sign's centre beside its door's centre (worlds: half a
                                 // 0.9 m door + 0.12 m + half a 0.30 m plate)
  double offset_sd_m = 0.15;     // (0, 3]: spread of a sign's place about that (doors of 0.8-1.0 m,
                                 // plates of 0.2-0.4 m)
  double plate_height_m = 0.19;  // (0, 2]: a plate's inside height (worlds: 0.20 m with a 5 mm border)
  double plate_size_sd = 0.08;   // [0, 1]: relative spread of real plates' heights about that
  double pixel_sd_px = 1.0;      // (0, 20]: a plate edge's and centre's position in the image
  double bearing_floor_sd_rad = 0.01;  // [0, 1]: the head camera's yaw against the heading (mount, gait)
  double camera_height_m = 1.6;  // [0, 3]: the head camera above the floor, looking level
  double sign_height_m = 1.5;    // [0, 3]: door signs' centre above the floor
  double max_height_error_m = 0.4;  // [0, 3]: a plate estimated farther off that height is not a door sign
  double max_range_m = 6.0;      // (0, 50]: plates ranged farther are not used (too few pixels)
  Eigen::Vector2d head_offset_m{0.1, 0.0};  // the head camera in the body frame (x ahead, y left)
  double gate_chi2 = 9.21;       // > 0: chi-square, 2 dof, 99 %
  double side_margin_chi2 = 6.0; // >= 0: the other side this close to the best: side ambiguous
  int iterations = 6;            // [1, 50]: Gauss-Newton iterations of the update
  void Validate() const;         // throws wf::InputError naming the field (sign_landmarks.*)
};

// One landmark per schema room with a door, placed in the world by `registration`.
std::vector<SignLandmark> SignLandmarksFromSchema(const Schema& schema, const PlanRegistration& registration);

// A plate in the head frame, where it is relative to the head camera.
struct SignSighting {
  std::string text;
  double range_m = 0;      // horizontal distance from the head camera to the plate's centre
  double bearing_rad = 0;  // from the camera's heading, counter-clockwise (left positive)
  double height_m = 0;     // the plate centre's height above the floor
  double range_sd_m = 0;
  double bearing_sd_rad = 0;
};
// The sighting of `reading` (nullopt for a line of text with no plate); `k` the head camera's.
std::optional<SignSighting> SightSign(const SignReading& reading, const sensors::CameraIntrinsics& k,
                                      const SignLandmarkOptions& options);

struct SignFix {
  bool accepted = false;
  std::string reason;          // why not: "not at a door sign's height", "too far to range", "no such
                               // room on the plan", "disagrees with the pose", "ambiguous: ..."
  std::string text;            // the sighting's text
  int landmark = -1;           // index into the landmarks of the best candidate
  int side = 0;                // +1 / -1 along the wall, 0 when the side was ambiguous
  double chi2 = 0;             // of the best candidate
  Eigen::Vector3d pose = Eigen::Vector3d::Zero();          // (x, y, heading) after the update
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();    // ... its covariance
};

// Why `sighting` places the walker nowhere, whatever the pose: "not at a door sign's height", "too
// far to range", "no such room on the plan"; empty when it can place them.
std::string SightingUnusable(const SignSighting& sighting, const std::vector<SignLandmark>& landmarks,
                             const SignLandmarkOptions& options);

// The update of `prior` (x, y, heading of the body, world plane) with covariance `P` by `sighting`
// (see above). Without an accepted fix, pose and covariance are the prior's.
SignFix FixFromSign(const Eigen::Vector3d& prior, const Eigen::Matrix3d& P, const SignSighting& sighting,
                    const std::vector<SignLandmark>& landmarks, const SignLandmarkOptions& options);

// The expected range and bearing of `place` from the head camera of a body at `pose` (x, y, heading),
// with the Jacobians in the pose (2x3) and in the place (2x2) when given.
Eigen::Vector2d SignMeasurement(const Eigen::Vector3d& pose, const Eigen::Vector2d& place,
                                const Eigen::Vector2d& head_offset_m, Eigen::Matrix<double, 2, 3>* H_pose = nullptr,
                                Eigen::Matrix2d* H_place = nullptr);

}  // namespace navstack
