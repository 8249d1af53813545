#include "sim/avatar.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <utility>
#include <fstream>
#include <numbers>
#include <sstream>

#include "common/error.h"

namespace sim {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;
// Gap between the capsule's bottom and the floor plane, so walking never makes floor contacts.
constexpr double kFloorClearanceM = 0.02;

void Require(bool ok, const char* field, double value, const char* expected) {
  if (ok) return;
  std::ostringstream msg;
  msg << "avatar." << field << " = " << value << ": must be " << expected;
  throw wf::InputError(msg.str());
}

std::chrono::nanoseconds SimTime(const mjData& d) {
  return std::chrono::nanoseconds(static_cast<long long>(std::llround(d.time * 1e9)));
}

int JointQpos(const mjModel& m, const std::string& name, int* dof) {
  const int j = RequireId(m, mjOBJ_JOINT, name);
  *dof = m.jnt_dofadr[j];
  return m.jnt_qposadr[j];
}

// Pose of a camera mounted on the walker (forward x, left y, up z) at `height_m`, `forward_m` ahead,
// pitched down by `pitch_rad`, as an OpenCV camera frame in the world.
Eigen::Isometry3d MountedCamera(const Eigen::Vector2d& p, double heading, double forward_m,
                                double height_m, double pitch_rad) {
  const Eigen::Matrix3d R_world_body =
      Eigen::AngleAxisd(heading, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  // Camera axes in the body frame: z forward (pitched down), x right, y down.
  const Eigen::Vector3d z(std::cos(pitch_rad), 0.0, -std::sin(pitch_rad));
  const Eigen::Vector3d x(0.0, -1.0, 0.0);
  const Eigen::Vector3d y = z.cross(x);
  Eigen::Matrix3d R_body_cam;
  R_body_cam << x, y, z;
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = R_world_body * R_body_cam;
  T.translation() = Eigen::Vector3d(p.x(), p.y(), 0.0) +
                    R_world_body * Eigen::Vector3d(forward_m, 0.0, height_m);
  return T;
}

}  // namespace

void AvatarOptions::Validate() const {
  if (name.empty() || name.find_first_not_of("abcdefghijklmnopqrstuvwxyz_") != std::string::npos) {
    throw wf::InputError("avatar.name = \"" + name + "\": must be lower-case letters and _");
  }
  Require(radius_m >= 0.1 && radius_m <= 0.5, "radius_m", radius_m, "in [0.1, 0.5]");
  Require(height_m >= 1.0 && height_m <= 2.2, "height_m", height_m, "in [1.0, 2.2]");
  Require(height_m > 2 * radius_m + kFloorClearanceM, "height_m", height_m,
          "> 2 radius_m + 0.02");
  Require(mass_kg > 0 && mass_kg <= 300, "mass_kg", mass_kg, "in (0, 300]");
  Require(head_camera_height_m > 0 && head_camera_height_m <= height_m, "head_camera_height_m",
          head_camera_height_m, "in (0, height_m]");
  Require(waist_camera_height_m > 0 && waist_camera_height_m <= height_m, "waist_camera_height_m",
          waist_camera_height_m, "in (0, height_m]");
  Require(waist_camera_pitch_deg >= 0 && waist_camera_pitch_deg <= 90, "waist_camera_pitch_deg",
          waist_camera_pitch_deg, "in [0, 90]");
  Require(camera_fovy_deg > 1 && camera_fovy_deg < 170, "camera_fovy_deg", camera_fovy_deg,
          "in (1, 170)");
  Require(camera_width >= 1 && camera_width <= 4096, "camera_width", camera_width, "in [1, 4096]");
  Require(camera_height >= 1 && camera_height <= 4096, "camera_height", camera_height,
          "in [1, 4096]");
  Require(head_bob_m >= 0 && head_bob_m <= 0.1, "head_bob_m", head_bob_m, "in [0, 0.1]");
  Require(step_frequency_hz > 0 && step_frequency_hz <= 5, "step_frequency_hz", step_frequency_hz,
          "in (0, 5]");
  Require(cane_period_s > 0 && cane_period_s <= 1, "cane_period_s", cane_period_s, "in (0, 1]");
  Require(cane_height_m > 0 && cane_height_m <= height_m, "cane_height_m", cane_height_m,
          "in (0, height_m]");
}

double HorizontalFovDeg(double fovy_deg, int width, int height) {
  return 2.0 * std::atan(std::tan(fovy_deg * kDeg / 2.0) * width / height) / kDeg;
}

std::string AvatarMjcf(const AvatarOptions& o) {
  o.Validate();
  const std::string& n = o.name;
  const double r = o.radius_m;
  const double pitch = o.waist_camera_pitch_deg * kDeg;
  std::ostringstream x;
  x.precision(9);
  // MuJoCo cameras look along their -z with x right and y up: for a body facing +x that is
  // xyaxes = (0 -1 0) and (sin p, 0, cos p) for a camera pitched down by p.
  x << "<body name=\"" << n << "\" pos=\"0 0 0\">\n"
    << "  <joint name=\"" << n << "_x\" type=\"slide\" axis=\"1 0 0\"/>\n"
    << "  <joint name=\"" << n << "_y\" type=\"slide\" axis=\"0 1 0\"/>\n"
    << "  <joint name=\"" << n << "_yaw\" type=\"hinge\" axis=\"0 0 1\"/>\n"
    << "  <geom name=\"" << n << "_body\" type=\"capsule\" group=\"3\" size=\"" << r
    << "\" fromto=\"0 0 " << r + kFloorClearanceM << " 0 0 " << o.height_m - r << "\" mass=\""
    << o.mass_kg << "\" friction=\"0.1 0.005 0.0001\" rgba=\"0.2 0.4 0.8 1\"/>\n"
    << "  <camera name=\"" << n << "_waist\" pos=\"" << 0.9 * r << " 0 " << o.waist_camera_height_m
    << "\" xyaxes=\"0 -1 0 " << std::sin(pitch) << " 0 " << std::cos(pitch) << "\" fovy=\""
    << o.camera_fovy_deg << "\"/>\n"
    << "  <body name=\"" << n << "_head\" pos=\"0 0 0\">\n"
    << "    <joint name=\"" << n << "_bob\" type=\"slide\" axis=\"0 0 1\"/>\n"
    << "    <inertial pos=\"0 0 " << o.head_camera_height_m
    << "\" mass=\"1\" diaginertia=\"0.01 0.01 0.01\"/>\n"
    << "    <camera name=\"" << n << "_head\" pos=\"0.1 0 " << o.head_camera_height_m
    << "\" xyaxes=\"0 -1 0 0 0 1\" fovy=\"" << o.camera_fovy_deg << "\"/>\n"
    << "  </body>\n"
    << "</body>\n";
  return x.str();
}

std::string InjectAvatar(std::string_view world_mjcf, const AvatarOptions& options) {
  const size_t at = world_mjcf.rfind("</worldbody>");
  if (at == std::string_view::npos) {
    throw wf::InputError("world MJCF has no </worldbody> to add the avatar to");
  }
  std::string out(world_mjcf.substr(0, at));
  out += AvatarMjcf(options);
  out += world_mjcf.substr(at);
  return out;
}

MjModelPtr LoadWorldWithAvatar(const std::filesystem::path& world_file,
                               const AvatarOptions& options) {
  std::ifstream in(world_file);
  if (!in) throw wf::InputError(world_file.string() + ": world file not found");
  std::stringstream text;
  text << in.rdbuf();
  try {
    return LoadModelFromString(InjectAvatar(text.str(), options), world_file.parent_path());
  } catch (const wf::InputError& e) {
    throw wf::InputError(world_file.string() + " with avatar: " + e.what());
  }
}

Avatar::Avatar(const mjModel& model, mjData& data, const AvatarOptions& options,
               const belt_model::BeltGeometry& geometry, const belt_model::UserProfile& profile,
               std::uint32_t seed, const Start& start, navstack::FajenWarrenOptions locomotion)
    : model_(model),
      data_(data),
      options_(options),
      geometry_(geometry),
      perception_(geometry, profile, seed),
      locomotion_([&] {
        options.Validate();
        if (!(model.opt.timestep > 0 && model.opt.timestep <= 0.01)) {
          std::ostringstream msg;
          msg << "world timestep = " << model.opt.timestep
              << " s: the avatar needs a physics step in (0, 0.01] s";
          throw wf::InputError(msg.str());
        }
        if (!start.position_m.allFinite() || !std::isfinite(start.heading_rad)) {
          std::ostringstream msg;
          msg << "avatar start = (" << start.position_m.x() << ", " << start.position_m.y() << "), heading "
              << start.heading_rad << " rad: must be finite";
          throw wf::InputError(msg.str());
        }
        locomotion.step_s = model.opt.timestep;
        locomotion.speed_mps = profile.walking_speed_mps;
        locomotion.min_speed_mps = std::min(locomotion.min_speed_mps, locomotion.speed_mps);
        locomotion.max_turn_on_spot_rad_s = profile.turn_on_spot_deg_s * std::numbers::pi / 180.0;
        return locomotion;
      }()) {
  const std::string& n = options_.name;
  body_ = RequireId(model_, mjOBJ_BODY, n);
  geom_ = RequireId(model_, mjOBJ_GEOM, n + "_body");
  head_camera_ = RequireId(model_, mjOBJ_CAMERA, n + "_head");
  waist_camera_ = RequireId(model_, mjOBJ_CAMERA, n + "_waist");
  qpos_x_ = JointQpos(model_, n + "_x", &dof_x_);
  qpos_y_ = JointQpos(model_, n + "_y", &dof_y_);
  qpos_yaw_ = JointQpos(model_, n + "_yaw", &dof_yaw_);
  qpos_bob_ = JointQpos(model_, n + "_bob", &dof_bob_);
  state_.position_m = start.position_m;
  state_.heading_rad = navstack::WrapAngle(start.heading_rad);
  data_.qpos[qpos_x_] = start.position_m.x();
  data_.qpos[qpos_y_] = start.position_m.y();
  data_.qpos[qpos_yaw_] = state_.heading_rad;
  data_.qpos[qpos_bob_] = 0.0;
  mj_forward(&model_, &data_);
}

std::chrono::nanoseconds Avatar::time() const { return SimTime(data_); }

void Avatar::SenseWithCane(const Eigen::Vector2d& p, double heading) {
  // The cane sweeps low in front: rays from the body's axis, reaching cane_length_m past the body.
  const double reach = options_.radius_m + perception_.profile().cane_length_m;
  std::vector<Eigen::Vector2d> hits;
  const mjtNum origin[3] = {p.x(), p.y(), options_.cane_height_m};
  // Groups 0-2 only: the same things cameras see (the avatar's own group 3 is left out).
  const mjtByte groups[mjNGROUP] = {1, 1, 1, 0, 0, 0};
  for (double a : perception_.CaneRayAngles()) {
    const mjtNum dir[3] = {std::cos(heading + a), std::sin(heading + a), 0.0};
    int geom_hit = -1;
    const mjtNum dist = mj_ray(&model_, &data_, origin, dir, groups, 1, body_, &geom_hit);
    if (geom_hit >= 0 && dist >= 0 && dist <= reach) {
      hits.emplace_back(p.x() + dist * dir[0], p.y() + dist * dir[1]);
    }
  }
  perception_.CaneTouches(hits, SimTime(data_));
}

void Avatar::Step() {
  const double dt = model_.opt.timestep;
  const std::chrono::nanoseconds now = SimTime(data_);
  // Where the body really is (a wall may have stopped it).
  const Eigen::Vector2d p(data_.qpos[qpos_x_], data_.qpos[qpos_y_]);
  state_.position_m = p;
  perception_.Update(now, p, state_.heading_rad);
  std::vector<navstack::Obstacle> obstacles;
  if (perception_.profile().cane) {
    if (data_.time + 1e-12 >= next_cane_s_) {
      SenseWithCane(p, state_.heading_rad);
      next_cane_s_ = data_.time + options_.cane_period_s;
    }
    for (const Eigen::Vector2d& q : perception_.RememberedObstacles(now)) {
      obstacles.push_back({q, 0.0});
    }
  }
  const bool stop = !perception_.walking() || perception_.turn_in_place(state_.heading_rad);
  locomotion_.Step(state_, perception_.BelievedGoal(p), obstacles, stop, perception_.speed_scale());

  const Eigen::Vector2d v = (state_.position_m - p) / dt;
  data_.qvel[dof_x_] = v.x();
  data_.qvel[dof_y_] = v.y();
  data_.qpos[qpos_yaw_] = state_.heading_rad;
  data_.qvel[dof_yaw_] = state_.heading_rate_rad_s;
  // Gait bob: one up-down cycle per step, its rate scaled by the walking speed.
  const double rate = 2.0 * std::numbers::pi * options_.step_frequency_hz *
                      (state_.speed_mps / locomotion_.options().speed_mps);
  gait_phase_rad_ = std::fmod(gait_phase_rad_ + rate * dt, 2.0 * std::numbers::pi);
  const double bob_scale = state_.speed_mps > 0 ? 1.0 : 0.0;
  data_.qpos[qpos_bob_] = bob_scale * options_.head_bob_m * std::sin(gait_phase_rad_);
  data_.qvel[dof_bob_] = bob_scale * options_.head_bob_m * rate * std::cos(gait_phase_rad_);

  mj_step(&model_, &data_);

  // MuJoCo's contacts are soft: pressed on every step, the capsule would sink into a wall. The
  // contacts at the new pose are found again and the body is pushed out along the deepest one's
  // normal (repeated for corners), so it never passes through. Each geom pressed on in the first pass
  // is a touch: a new one when it was not touched at the last step, else the open one goes on.
  const std::chrono::nanoseconds step_end = SimTime(data_);
  // The other geom of a contact of the body, and the contact's unit normal pointing away from it
  // (frame[0..2] points from geom1 toward geom2); zero when MuJoCo gives none.
  const auto other_of = [&](const mjContact& c) { return c.geom1 == geom_ ? c.geom2 : c.geom1; };
  const auto away_from = [&](const mjContact& c) {
    const Eigen::Vector2d n = (c.geom1 == geom_ ? -1.0 : 1.0) * Eigen::Vector2d(c.frame[0], c.frame[1]);
    return n.norm() > 1e-9 ? Eigen::Vector2d(n.normalized()) : Eigen::Vector2d::Zero();
  };
  const auto open_for = [](std::vector<std::pair<int, size_t>>& list, int geom) {
    return std::find_if(list.begin(), list.end(), [&](const auto& o) { return o.first == geom; });
  };
  std::vector<std::pair<int, size_t>> still_open;
  bool touching = false;
  for (int pass = 0; pass < 3; ++pass) {
    mj_kinematics(&model_, &data_);
    mj_collision(&model_, &data_);
    const mjContact* deepest = nullptr;
    for (int i = 0; i < data_.ncon; ++i) {
      const mjContact& c = data_.contact[i];
      if ((c.geom1 != geom_ && c.geom2 != geom_) || c.dist > 0) continue;
      if (!deepest || c.dist < deepest->dist) deepest = &c;
      if (pass > 0) continue;
      const int other = other_of(c);
      if (auto it = open_for(still_open, other); it != still_open.end()) {  // another contact of the same geom
        touches_[it->second].depth_m = std::max(touches_[it->second].depth_m, -c.dist);
      } else if (auto was = open_for(open_touches_, other); was != open_touches_.end()) {  // touched last step
        Touch& t = touches_[was->second];
        t.end = step_end;
        t.depth_m = std::max(t.depth_m, -c.dist);
        still_open.push_back(*was);
      } else {
        const char* name = mj_id2name(&model_, mjOBJ_GEOM, other);
        touches_.push_back({now, step_end, Eigen::Vector2d(c.pos[0], c.pos[1]),
                            name ? std::string(name) : "geom " + std::to_string(other), -c.dist,
                            std::max(0.0, -v.dot(away_from(c)))});
        still_open.emplace_back(other, touches_.size() - 1);
      }
    }
    if (!deepest) break;
    touching = true;
    const Eigen::Vector2d n = away_from(*deepest);
    if (n.isZero()) break;
    const double depth = -deepest->dist + 1e-5;
    data_.qpos[qpos_x_] += depth * n.x();
    data_.qpos[qpos_y_] += depth * n.y();
    Eigen::Vector2d qv(data_.qvel[dof_x_], data_.qvel[dof_y_]);
    if (qv.dot(n) < 0) {
      qv -= qv.dot(n) * n;  // the velocity into the wall is gone as well
      data_.qvel[dof_x_] = qv.x();
      data_.qvel[dof_y_] = qv.y();
    }
  }
  open_touches_ = std::move(still_open);
  in_contact_ = touching;
  state_.position_m = Eigen::Vector2d(data_.qpos[qpos_x_], data_.qpos[qpos_y_]);
}

void Avatar::MoveTo(const Eigen::Vector2d& position_m) {
  if (!position_m.allFinite()) throw wf::InputError("avatar MoveTo: the position must be finite");
  state_.position_m = position_m;
  state_.speed_mps = 0.0;
  state_.heading_rate_rad_s = 0.0;
  data_.qpos[qpos_x_] = position_m.x();
  data_.qpos[qpos_y_] = position_m.y();
  data_.qvel[dof_x_] = data_.qvel[dof_y_] = data_.qvel[dof_yaw_] = 0.0;
  mj_forward(&model_, &data_);
}

void Avatar::Advance(std::chrono::nanoseconds duration) {
  const double end_s = data_.time + std::chrono::duration<double>(duration).count();
  while (data_.time + 0.5 * model_.opt.timestep < end_s) {
    const double before_s = data_.time;
    Step();
    if (!(data_.time > before_s + 0.5 * model_.opt.timestep)) {
      // mj_step resets mjData (time 0) when a position, velocity or acceleration is not finite or
      // explodes; its warning counters say which.
      std::string why;
      const std::pair<int, const char*> warnings[] = {{mjWARN_BADQPOS, "position"},
                                                      {mjWARN_BADQVEL, "velocity"},
                                                      {mjWARN_BADQACC, "acceleration"}};
      for (const auto& [w, name] : warnings) {
        if (data_.warning[w].number > 0) why += std::string(why.empty() ? "" : ", ") + "bad " + name;
      }
      char b[200];
      std::snprintf(b, sizeof(b), "simulated time stopped advancing at t = %.3f s (%s; the walker at (%g, %g), heading %g rad)",
                    before_s, why.empty() ? "a step made no progress" : ("MuJoCo reset the state: " + why).c_str(),
                    state_.position_m.x(), state_.position_m.y(), state_.heading_rad);
      throw SimulationStalled(b);
    }
  }
}

AvatarPose Avatar::pose() const {
  AvatarPose out;
  out.time = SimTime(data_);
  out.position_m = Eigen::Vector2d(data_.qpos[qpos_x_], data_.qpos[qpos_y_]);
  out.heading_rad = navstack::WrapAngle(data_.qpos[qpos_yaw_]);
  out.speed_mps = std::hypot(data_.qvel[dof_x_], data_.qvel[dof_y_]);
  out.T_world_head_camera =
      MountedCamera(out.position_m, out.heading_rad, 0.1,
                    options_.head_camera_height_m + data_.qpos[qpos_bob_], 0.0);
  out.T_world_waist_camera =
      MountedCamera(out.position_m, out.heading_rad, 0.9 * options_.radius_m,
                    options_.waist_camera_height_m, options_.waist_camera_pitch_deg * kDeg);
  return out;
}

}  // namespace sim
