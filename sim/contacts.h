// Contacts between the walker's body and the world, counted the way the walker lives them.
//
// The avatar records touches: one per geom, from the physics step where the body first presses on it to
// the last step it still does (sim/avatar.h). A touch is physics, not an experience: a shoulder sliding
// along a wall touches its next box, and a body pushed out of a wall chatters back into it a few
// milliseconds later. MergeContacts turns touches into contact events: one event of a kind lasts until
// the body has been free of that kind of contact for `free_s` (0.5 s by default), so a wall pressed on
// for two seconds, or hit four times within 14 ms, is one scrape.
//
// Kinds, from the geom names the world writer gives (worlds/mjcf_writer.cc): `wall` or `wall_<n>` is a
// wall or door-jamb scrape (sealed doors are wall boxes too); anything else the body can touch (an
// `obstacle_<n>`, furniture, a step) is an obstacle collision.
#pragma once

#include <chrono>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

namespace sim {

enum class ContactKind { kObstacle, kScrape };
// "obstacle" | "scrape".
const char* ContactKindName(ContactKind kind);
ContactKind ContactKindOf(std::string_view geom);

// One touch of one geom: from the step that found the body pressing on it to the last such step.
struct Touch {
  std::chrono::nanoseconds start{0}, end{0};
  Eigen::Vector2d position_m = Eigen::Vector2d::Zero();  // where it began, in the world plane
  std::string geom;                                       // name of the geom ("geom <id>" when unnamed)
  double depth_m = 0;    // deepest penetration over the touch, before the body was pushed out
  double speed_mps = 0;  // the walker's speed into the surface at the first step (along its normal)
};

struct ContactEvent {
  ContactKind kind = ContactKind::kObstacle;
  std::chrono::nanoseconds start{0}, end{0};
  Eigen::Vector2d position_m = Eigen::Vector2d::Zero();  // the first touch's
  std::string geom;                                       // the first touch's
  double depth_m = 0, speed_mps = 0;                      // the largest over its touches
  int touches = 0;
};

// Events by start time (ties: obstacle first). Touches need not be sorted. Throws std::invalid_argument
// for a negative free_s.
std::vector<ContactEvent> MergeContacts(const std::vector<Touch>& touches,
                                        std::chrono::nanoseconds free = std::chrono::milliseconds(500));

}  // namespace sim
