// A hand-made PlanTruth for tests: a double-loaded corridor 12 m long and 3 m wide with three rooms
// on each side (601-603 south, 604-606 north), one 0.9 m door per room at the room's centre, walls
// 0.15 m thick, 0.02 m/px, and an EXIT landmark at the east end.
//
// World frame (metres): corridor walls on y = 4 and y = 7, outer walls y = 0 and y = 11, x = 0 and
// x = 12, partitions x = 4 and x = 8; doors centred at x = 2, 6, 10; corridor centre line y = 5.5.
#pragma once

#include "worlds/plan_truth.h"

namespace wftest {

inline constexpr double kWallThicknessM = 0.15;
inline constexpr double kDoorWidthM = 0.9;
inline constexpr double kCorridorY = 5.5;
inline constexpr double kDoorX[3] = {2.0, 6.0, 10.0};

worlds::PlanTruth CorridorTruth();

}  // namespace wftest
