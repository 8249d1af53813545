// Synthetic floor plans of institutional buildings with exact truth.
//
// A plan is a corridor layout (double-loaded, L, T, or a loop around a core) with numbered rooms on its
// sides (a double-loaded one may be made half-turn symmetric, or given a doorless stretch) and the landmark spaces STAIRS, ELEVATOR, MEN, WOMEN and one or two EXIT doors, drawn the way
// posted plans are drawn: walls as thick dark lines or as double thin lines with hatching, doors as the
// D-shape (gap, leaf, quarter arc), room numbers in a TrueType font inside the rooms near their doors.
// The snapshot mode turns the clean plan into what a phone photo of the posted plan looks like.
//
// Deterministic: the same options give byte-identical images and truth (all randomness comes from a
// std::mt19937 seeded with options.seed). Not thread-safe to share one call's outputs while writing, but
// separate calls may run concurrently.
#pragma once

#include <string>

#include <opencv2/core.hpp>

#include "worlds/plan_truth.h"

namespace worlds {

struct PlanGeneratorOptions {
  unsigned seed = 1;
  std::string layout = "double";     // double | L | T | loop
  int rooms = 20;                    // numbered rooms, [10, 60]
  std::string wall_style = "solid";  // solid (thick dark lines) | double (double thin lines with hatching)
  bool snapshot = false;             // phone-photo look
  double scale_m_per_px = 0.05;      // metres per pixel of the clean plan, [0.02, 0.1]
  int floor = 6;                     // [1, 99]; labels are floor * 100 + 1..99 (601.., or 1201.. for 12)
  // Layout double only. symmetric: the two sides mirror each other under a half turn about the plan's
  // centre (room sizes, door positions and leaves, the restrooms opposite the stairs and elevator, an
  // EXIT at both ends), so that walls and doors alone cannot tell the two walking directions apart;
  // only the room numbers can. Needs an even number of rooms (half on each side).
  bool symmetric = false;
  // Layout double only: a stretch of corridor this long, somewhere in its middle third or so, with no
  // door on either side (blank walls of two doorless spaces); 0 for none. [0, 60] m.
  double blank_corridor_m = 0.0;
  // Throws wf::InputError naming the field, e.g. "plan.rooms = 5: must be in [10, 60]".
  void Validate() const;
};

struct GeneratedPlan {
  cv::Mat clean;    // CV_8UC3 BGR, the plan as drawn
  cv::Mat image;    // what a camera would see: the clean plan itself, or the snapshot
  PlanTruth truth;  // in clean-plan pixels; H_snapshot_plan set in snapshot mode
};

// Throws wf::InputError for invalid options, wf::EnvironmentError when the DejaVu fonts
// (/usr/share/fonts/truetype/dejavu/, Debian's fonts-dejavu-core) are missing.
GeneratedPlan GeneratePlan(const PlanGeneratorOptions& options);

// Draws a wall across `door`'s gap on `image` (the clean plan of `truth`, BGR, drawn in place): its
// swing arc painted out, the walls the arc crossed drawn again, the gap closed by a wall as thick as
// the one the door sits in (DoorWallThickness). `truth` is left as it is: a plan that is wrong (a wall
// drawn where the building has a door) is this alone; sealing the door in the building too is the
// caller's (drop the door from the truth and add the wall).
void DrawWallOverDoor(const PlanTruth& truth, const Door& door, cv::Mat& image);
// The thickness (px) of the wall `door` sits in: of the walls that end at its gap.
double DoorWallThickness(const PlanTruth& truth, const Door& door);

}  // namespace worlds
