#include "sim/sim_pose_sensor.h"

namespace sim {

navstack::PoseReading SimPoseSensor::Read() const {
  const AvatarPose p = avatar_.pose();
  navstack::PoseReading r;
  r.time = p.time;
  r.position_m = p.position_m;
  r.heading_rad = p.heading_rad;
  r.T_world_waist_camera = p.T_world_waist_camera;
  return r;
}

}  // namespace sim
