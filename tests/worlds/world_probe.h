// Probes of a built MuJoCo world for the worlds tests: ray casts, point-in-wall checks and a capsule
// swept through the world, plus an exact 2-D ray cast against a truth's wall rectangles (what the
// built world must reproduce).
#pragma once

#include <filesystem>
#include <string>

#include <Eigen/Core>
#include <mujoco/mujoco.h>

#include "sim/mujoco_model.h"
#include "worlds/plan_truth.h"

namespace wftest {

// Distance along the ray to the first geom, -1 if none. `groups` null: every geom group (collision
// boxes in group 3 included); otherwise a mjNGROUP mask.
double Ray(const mjModel& m, mjData& d, const Eigen::Vector3d& from, const Eigen::Vector3d& dir,
           const mjtByte* groups = nullptr);
// Groups 0-2 only: what cameras see.
inline constexpr mjtByte kVisibleGroups[mjNGROUP] = {1, 1, 1, 0, 0, 0};

// Point inside any colliding box geom (walls, steps, obstacles, proxies).
bool InsideAnyWall(const mjModel& m, const mjData& d, const Eigen::Vector3d& p);

// The world of `world_xml` plus a free capsule (radius 0.25 m, half length 0.45 m, centre 1.0 m
// above the floor), loaded once; Hits sweeps it from a to b in 2 cm steps and counts the poses at
// which it touches any colliding geom.
class CapsuleProbe {
 public:
  explicit CapsuleProbe(const std::filesystem::path& world_xml);
  int Hits(const Eigen::Vector2d& a, const Eigen::Vector2d& b);

 private:
  sim::MjModelPtr m_;
  sim::MjDataPtr d_;
};
int CapsuleHits(const std::filesystem::path& world_xml, const Eigen::Vector2d& a, const Eigen::Vector2d& b);

// First hit (metres) of the 2-D ray from `from` along `dir` with the truth's wall rectangles grown
// by `grow_m` on every side (negative: shrunk); -1 if none.
double TruthRay(const worlds::PlanTruth& truth, const Eigen::Vector2d& from, const Eigen::Vector2d& dir,
                double grow_m = 0.0);
// Point inside a truth wall rectangle grown by `grow_m`.
bool InsideTruthWall(const worlds::PlanTruth& truth, const Eigen::Vector2d& p, double grow_m = 0.0);

}  // namespace wftest
