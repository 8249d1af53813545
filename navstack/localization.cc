#include "navstack/localization.h"

namespace navstack {

PoseEstimate OracleLocalizer::Update(const sensors::RgbdFrame& frame) {
  const PoseReading r = sensor_.Read();
  PoseEstimate e;
  e.time = frame.timestamp;
  e.position_m = r.position_m;
  e.heading_rad = r.heading_rad;
  e.T_world_camera = r.T_world_waist_camera;
  e.valid = true;
  return e;
}

}  // namespace navstack
