// libFuzzer target for the TUM RGB-D text formats: rgb.txt / depth.txt lists (sensors/tum_log.h),
// intrinsics.txt, and trajectories (groundtruth.txt and estimates, sensors/trajectory.h). Every
// input goes through all three readers.
//
// Properties checked, besides "no crash, no out-of-bounds read, no UB" (ASan, UBSan):
//  - a reader either returns or throws wf::InputError whose one-line message starts with the source
//    name; any other exception escapes and libFuzzer reports it;
//  - a list read has strictly increasing stamps; written back as `stamp file` lines it reads the
//  same;
//  - a trajectory read has strictly increasing stamps and orthonormal rotations;
//  FormatTumTrajectory
//    of it reads back to the same stamps and translations (bit for bit) and rotations (to 1e-12);
//    InterpolatePose at a stamp returns that pose, between two stamps a rigid pose;
//  - AssociateTimestamps on the list's stamps (even lines against odd lines) matches a brute-force
//    greedy matching.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <string>
#include <tuple>
#include <vector>

#include "common/error.h"
#include "fuzz/fuzz_check.h"
#include "sensors/trajectory.h"
#include "sensors/tum_log.h"

namespace {

using sensors::Timestamp;

using fuzz::Check;
using fuzz::CheckMessage;

// associate.py's greedy matching, the slow obvious way.
std::vector<std::pair<size_t, size_t>> BruteForceAssociate(const std::vector<Timestamp>& a,
                                                           const std::vector<Timestamp>& b,
                                                           Timestamp max_dt) {
  std::vector<std::tuple<Timestamp, size_t, size_t>> c;
  for (size_t i = 0; i < a.size(); ++i) {
    for (size_t j = 0; j < b.size(); ++j) {
      const Timestamp d = a[i] > b[j] ? a[i] - b[j] : b[j] - a[i];
      if (d < max_dt) c.emplace_back(d, i, j);
    }
  }
  std::sort(c.begin(), c.end());
  std::vector<bool> ua(a.size()), ub(b.size());
  std::vector<std::pair<size_t, size_t>> out;
  for (const auto& [d, i, j] : c) {
    if (ua[i] || ub[j]) continue;
    ua[i] = ub[j] = true;
    out.emplace_back(i, j);
  }
  std::sort(out.begin(), out.end());
  return out;
}

void FuzzList(const std::string& text) {
  std::istringstream in(text);
  std::vector<sensors::TumListEntry> list;
  try {
    list = sensors::ReadTumList(in, "rgb.txt");
  } catch (const wf::InputError& e) {
    CheckMessage(e, "rgb.txt");
    return;
  }
  std::string again;
  for (size_t i = 0; i < list.size(); ++i) {
    Check(list[i].t >= Timestamp(0), "stamps are not negative");
    Check(!list[i].file.empty(), "file names are not empty");
    if (i > 0) Check(list[i].t > list[i - 1].t && list[i].line > list[i - 1].line, "increasing");
    const std::string stamp = sensors::FormatTumTimestamp(list[i].t);
    Check(sensors::ParseTumTimestamp(stamp, "x") == list[i].t, "stamp round trip");
    again += stamp + " " + list[i].file + "\n";
  }
  std::istringstream in2(again);
  const auto back = sensors::ReadTumList(in2, "again");
  Check(back.size() == list.size(), "list round trip size");
  for (size_t i = 0; i < list.size(); ++i) {
    Check(back[i].t == list[i].t && back[i].file == list[i].file, "list round trip");
  }

  std::vector<Timestamp> a, b;
  for (size_t i = 0; i < list.size(); ++i) (i % 2 ? b : a).push_back(list[i].t);
  if (a.size() * b.size() <= 4096) {
    const Timestamp max_dt = std::chrono::milliseconds(20);
    Check(sensors::AssociateTimestamps(a, b, max_dt) == BruteForceAssociate(a, b, max_dt),
          "association matches brute force");
  }
}

bool Orthonormal(const Eigen::Matrix3d& R) {
  return R.allFinite() &&
         (R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() < 1e-9 &&
         R.determinant() > 0;
}

void FuzzTrajectory(const std::string& text) {
  std::istringstream in(text);
  sensors::Trajectory traj;
  try {
    traj = sensors::ReadTumTrajectory(in, "groundtruth.txt");
  } catch (const wf::InputError& e) {
    CheckMessage(e, "groundtruth.txt");
    return;
  }
  for (size_t i = 0; i < traj.size(); ++i) {
    Check(traj[i].t >= Timestamp(0), "stamps are not negative");
    if (i > 0) Check(traj[i].t > traj[i - 1].t, "stamps increase");
    Check(Orthonormal(traj[i].T_world_camera.linear()), "rotation is orthonormal");
    Check(traj[i].T_world_camera.translation().allFinite(), "translation is finite");
  }
  std::istringstream in2(sensors::FormatTumTrajectory(traj, "again"));
  const sensors::Trajectory back = sensors::ReadTumTrajectory(in2, "again");
  Check(back.size() == traj.size(), "trajectory round trip size");
  for (size_t i = 0; i < traj.size(); ++i) {
    Check(back[i].t == traj[i].t, "stamp round trip");
    Check(back[i].T_world_camera.translation() == traj[i].T_world_camera.translation(),
          "translation round trip is exact");
    Check(
        (back[i].T_world_camera.linear() - traj[i].T_world_camera.linear()).cwiseAbs().maxCoeff() <
            1e-12,
        "rotation round trip");
  }
  const Timestamp gap = std::chrono::seconds(1);
  for (size_t i = 0; i < traj.size() && i < 64; ++i) {
    const auto at = sensors::InterpolatePose(traj, traj[i].t, gap);
    Check(at && at->matrix() == traj[i].T_world_camera.matrix(), "pose at a stamp is that pose");
    if (i + 1 < traj.size()) {
      const Timestamp mid = traj[i].t + (traj[i + 1].t - traj[i].t) / 2;
      const auto between = sensors::InterpolatePose(traj, mid, gap);
      Check(between.has_value() == (traj[i + 1].t - traj[i].t <= gap), "gap honoured");
      if (between) {
        Check(Orthonormal(between->linear()) && between->translation().allFinite(),
              "interpolated pose is rigid");
      }
    }
  }
}

void FuzzIntrinsics(const std::string& text) {
  std::istringstream in(text);
  try {
    const sensors::CameraIntrinsics k = sensors::ReadTumIntrinsics(in, "intrinsics.txt");
    k.Validate("again");  // what was returned is valid
  } catch (const wf::InputError& e) {
    CheckMessage(e, "intrinsics.txt");
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  FuzzList(text);
  FuzzTrajectory(text);
  FuzzIntrinsics(text);
  return 0;
}
