// Stamped camera trajectories in the TUM RGB-D benchmark's text format, and exact TUM timestamps.
//
// File format: one pose per line, `timestamp tx ty tz qx qy qz qw` (seconds, metres, unit quaternion of
// the camera's orientation in the world), `#` starts a comment line, blank lines are skipped. Timestamps
// must increase strictly. Timestamps are parsed exactly (decimal digits to integer nanoseconds, no
// floating-point rounding), so reading and writing a log reproduces its stamps.
#pragma once

#include <filesystem>
#include <istream>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "sensors/rgbd_frame.h"

namespace sensors {

struct StampedPose {
  Timestamp t{0};              // since the Unix epoch for TUM logs
  Eigen::Isometry3d T_world_camera = Eigen::Isometry3d::Identity();
};
using Trajectory = std::vector<StampedPose>;

// "1305031102.175304" -> 1305031102175304000 ns. Throws wf::InputError(`where`: ...) when `text` is not
// a non-negative decimal number with at most 9 fractional digits, or is beyond int64 nanoseconds
// (9223372036.854775807 s, the year 2262).
Timestamp ParseTumTimestamp(const std::string& text, const std::string& where);
// 6 fractional digits (TUM's own precision) unless the stamp needs more; never rounds.
std::string FormatTumTimestamp(Timestamp t);

// Throws wf::InputError naming `path:line` for a missing file, a malformed line (not 8 numbers, a
// quaternion far from unit length) or a timestamp not after the previous one.
Trajectory ReadTumTrajectory(const std::filesystem::path& path);
// The same from a stream; messages name `source` (a path, or a name for text held in memory).
Trajectory ReadTumTrajectory(std::istream& in, const std::string& source);
// Writes atomically with enough digits that reading it back gives the same doubles.
void WriteTumTrajectory(const std::filesystem::path& path, const Trajectory& trajectory,
                        const std::string& header_comment = "");
// The text WriteTumTrajectory writes.
std::string FormatTumTrajectory(const Trajectory& trajectory, const std::string& header_comment = "");

// Pose at `t` by linear interpolation of position and slerp of orientation between the two bracketing
// poses, when both exist and are at most `max_gap` apart; std::nullopt otherwise. Requires a sorted
// trajectory (as ReadTumTrajectory returns).
std::optional<Eigen::Isometry3d> InterpolatePose(const Trajectory& trajectory, Timestamp t,
                                                 Timestamp max_gap);

}  // namespace sensors
