#include "sensors/trajectory.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "common/atomic_file.h"
#include "common/error.h"

namespace sensors {

Timestamp ParseTumTimestamp(const std::string& text, const std::string& where) {
  auto fail = [&]() -> Timestamp {
    throw wf::InputError(where + ": timestamp \"" + text +
                         "\" is not a decimal number of seconds like 1305031102.175304");
  };
  const size_t dot = text.find('.');
  const std::string whole = text.substr(0, dot);
  const std::string frac = dot == std::string::npos ? "" : text.substr(dot + 1);
  if (whole.empty() || whole.size() > 11 || frac.size() > 9) return fail();
  for (char c : whole) {
    if (c < '0' || c > '9') return fail();
  }
  for (char c : frac) {
    if (c < '0' || c > '9') return fail();
  }
  // Nanoseconds in int64: at most 9223372036.854775807 s (11 whole digits can overflow it).
  constexpr int64_t kMaxSeconds = INT64_MAX / 1000000000LL, kMaxFracNs = INT64_MAX % 1000000000LL;
  const int64_t seconds = std::stoll(whole);  // at most 11 digits: fits
  int64_t frac_ns = 0, scale = 100000000LL;
  for (char c : frac) {
    frac_ns += (c - '0') * scale;
    scale /= 10;
  }
  if (seconds > kMaxSeconds || (seconds == kMaxSeconds && frac_ns > kMaxFracNs)) {
    throw wf::InputError(where + ": timestamp \"" + text +
                         "\" is out of range: at most 9223372036.854775807 s");
  }
  return Timestamp(seconds * 1000000000LL + frac_ns);
}

std::string FormatTumTimestamp(Timestamp t) {
  const int64_t ns = t.count();
  WF_DEMAND(ns >= 0);
  char buf[48];
  if (ns % 1000 == 0) {
    std::snprintf(buf, sizeof buf, "%lld.%06lld", static_cast<long long>(ns / 1000000000LL),
                  static_cast<long long>((ns % 1000000000LL) / 1000));
  } else {
    std::snprintf(buf, sizeof buf, "%lld.%09lld", static_cast<long long>(ns / 1000000000LL),
                  static_cast<long long>(ns % 1000000000LL));
  }
  return buf;
}

Trajectory ReadTumTrajectory(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw wf::InputError(path.string() + ": trajectory file not found or unreadable");
  return ReadTumTrajectory(in, path.string());
}

Trajectory ReadTumTrajectory(std::istream& in, const std::string& source) {
  Trajectory out;
  std::string line;
  for (int line_no = 1; std::getline(in, line); ++line_no) {
    const size_t first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos || line[first] == '#') continue;
    const std::string where = source + ":" + std::to_string(line_no);
    std::istringstream fields(line);
    std::string stamp;
    fields >> stamp;
    double v[7];
    for (double& x : v) {
      if (!(fields >> x) || !std::isfinite(x)) {
        throw wf::InputError(where + ": expected 8 numbers `timestamp tx ty tz qx qy qz qw`");
      }
    }
    std::string extra;
    if (fields >> extra) {
      throw wf::InputError(where + ": expected 8 numbers `timestamp tx ty tz qx qy qz qw`, found more");
    }
    StampedPose p;
    p.t = ParseTumTimestamp(stamp, where);
    Eigen::Quaterniond q(v[6], v[3], v[4], v[5]);
    if (std::abs(q.norm() - 1.0) > 1e-2) {
      throw wf::InputError(where + ": quaternion norm " + std::to_string(q.norm()) +
                           ", expected a unit quaternion");
    }
    p.T_world_camera = Eigen::Isometry3d::Identity();
    p.T_world_camera.linear() = q.normalized().toRotationMatrix();
    p.T_world_camera.translation() = Eigen::Vector3d(v[0], v[1], v[2]);
    if (!out.empty() && p.t <= out.back().t) {
      throw wf::InputError(where + ": timestamp " + stamp + " is not after the previous line's");
    }
    out.push_back(p);
  }
  return out;
}

void WriteTumTrajectory(const std::filesystem::path& path, const Trajectory& trajectory,
                        const std::string& header_comment) {
  wf::WriteFileAtomically(path, FormatTumTrajectory(trajectory, header_comment));
}

std::string FormatTumTrajectory(const Trajectory& trajectory, const std::string& header_comment) {
  std::ostringstream out;
  if (!header_comment.empty()) out << "# " << header_comment << "\n";
  out << "# timestamp tx ty tz qx qy qz qw\n";
  char buf[256];
  for (const StampedPose& p : trajectory) {
    const Eigen::Quaterniond q(p.T_world_camera.rotation());
    const Eigen::Vector3d t = p.T_world_camera.translation();
    std::snprintf(buf, sizeof buf, "%s %.17g %.17g %.17g %.17g %.17g %.17g %.17g\n",
                  FormatTumTimestamp(p.t).c_str(), t.x(), t.y(), t.z(), q.x(), q.y(), q.z(), q.w());
    out << buf;
  }
  return out.str();
}

std::optional<Eigen::Isometry3d> InterpolatePose(const Trajectory& trajectory, Timestamp t,
                                                 Timestamp max_gap) {
  auto it = std::lower_bound(trajectory.begin(), trajectory.end(), t,
                             [](const StampedPose& p, Timestamp x) { return p.t < x; });
  if (it == trajectory.end()) return std::nullopt;
  if (it->t == t) return it->T_world_camera;
  if (it == trajectory.begin()) return std::nullopt;
  const StampedPose& b = *it;
  const StampedPose& a = *(it - 1);
  if (b.t - a.t > max_gap) return std::nullopt;
  const double s = static_cast<double>((t - a.t).count()) / static_cast<double>((b.t - a.t).count());
  const Eigen::Quaterniond qa(a.T_world_camera.rotation()), qb(b.T_world_camera.rotation());
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = qa.slerp(s, qb).toRotationMatrix();
  T.translation() =
      (1.0 - s) * a.T_world_camera.translation() + s * b.T_world_camera.translation();
  return T;
}

}  // namespace sensors
