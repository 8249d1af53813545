// The TUM RGB-D benchmark's log format as an RgbdSource and as a sink.
//
// A log folder holds rgb.txt and depth.txt (`timestamp filename` per line, `#` comments), the PNGs they
// name (RGB 8-bit colour; depth 16-bit, metres = value / 5000, 0 = no reading), optionally
// groundtruth.txt (see trajectory.h) and, in logs this project writes, intrinsics.txt
// (`width height fx fy cx cy`). Logs from other datasets may declare their depth unit in
// depth_scale.txt: one number, depth units per metre (1000 for millimetres); `#` comment lines. RGB and depth are paired the way TUM's associate.py pairs them: all pairs
// closer than max_association_dt_s, best first, each stamp used once, then sorted by RGB time.
// Frame timestamps are the RGB stamps, in nanoseconds since the Unix epoch (the log's own clock).
// T_world_camera is the ground truth interpolated at the RGB stamp when groundtruth.txt covers it.
#pragma once

#include <filesystem>
#include <istream>
#include <optional>
#include <string>
#include <vector>

#include "sensors/rgbd_source.h"
#include "sensors/trajectory.h"

namespace sensors {

// Depth PNG units per metre that a log (depth_scale.txt), TumLogOptions or a command-line flag may
// declare: (0, kMaxDepthUnitsPerM]; 1e6 is a micrometre unit, finer than any depth sensor resolves.
inline constexpr double kMaxDepthUnitsPerM = 1e6;
// Returns `units_per_m` when it is in that range; else throws wf::InputError
// "<name> = <value>: must be in (0, 1e+06] depth units per metre (1000 for millimetres)".
double CheckDepthUnitsPerM(double units_per_m, const std::string& name);

struct TumLogOptions {
  // Intrinsics of the frames; when unset, intrinsics.txt in the log, else TUM's default for registered
  // depth (525, 525, 319.5, 239.5 at 640x480).
  std::optional<CameraIntrinsics> intrinsics;
  // Depth PNG units per metre; when unset, depth_scale.txt in the log, else TUM's 5000. CheckDepthUnitsPerM.
  std::optional<double> depth_units_per_m;
  double max_association_dt_s = 0.02;   // (0, 1]
  double max_groundtruth_gap_s = 0.05;  // (0, 10]: longer gaps give no pose
  long max_frames = 0;                  // 0 = all
  void Validate() const;                // throws wf::InputError naming the field
};

// One line of rgb.txt or depth.txt.
struct TumListEntry {
  Timestamp t{0};
  std::string file;  // relative to the log folder
  int line = 0;      // 1-based line in the list file
};
// Throws wf::InputError naming `path:line` for a malformed line or a stamp not after the previous one.
std::vector<TumListEntry> ReadTumList(const std::filesystem::path& path);
// The same from a stream; messages name `source` (a path, or a name for text held in memory).
std::vector<TumListEntry> ReadTumList(std::istream& in, const std::string& source);

// intrinsics.txt: ReadIntrinsicsLine (camera_intrinsics.h), whose messages name `source:line`.
CameraIntrinsics ReadTumIntrinsics(std::istream& in, const std::string& source);

// associate.py's greedy matching: indices (i into a, j into b) of pairs with |a_i - b_j| < max_dt, best
// first, each index used once; returned sorted by i. Inputs need not be sorted.
std::vector<std::pair<size_t, size_t>> AssociateTimestamps(const std::vector<Timestamp>& a,
                                                           const std::vector<Timestamp>& b,
                                                           Timestamp max_dt);

class TumSource : public RgbdSource {
 public:
  // Reads and checks the lists (and ground truth) now, and that every file they name exists; decodes
  // images in Next(). Throws wf::InputError naming the file and line.
  explicit TumSource(const std::filesystem::path& dir, const TumLogOptions& options = {});

  std::string name() const override { return "tum:" + dir_.string(); }
  CameraIntrinsics intrinsics() const override { return intrinsics_; }
  size_t frame_count() const { return pairs_.size(); }
  const Trajectory& groundtruth() const { return groundtruth_; }
  double depth_units_per_m() const { return depth_units_per_m_; }
  // Whether the option or depth_scale.txt gave the depth unit (false: TUM's default was assumed).
  bool depth_scale_declared() const { return depth_scale_declared_; }

 private:
  std::optional<RgbdFrame> DoNext() override;

  std::filesystem::path dir_;
  TumLogOptions options_;
  CameraIntrinsics intrinsics_;
  std::vector<TumListEntry> rgb_, depth_;
  std::vector<std::pair<size_t, size_t>> pairs_;
  Trajectory groundtruth_;
  double depth_units_per_m_ = 5000.0;
  bool depth_scale_declared_ = false;
  size_t next_ = 0;
};

// Writes frames as a TUM log. Images are written as they come (each atomically); the list files,
// associations.txt, groundtruth.txt (when every frame had a pose) and intrinsics.txt are written by
// Finish(), so a log without rgb.txt is visibly incomplete. Depth is rounded to 1/5000 m.
class TumWriter {
 public:
  // Creates `dir` (and rgb/, depth/); throws wf::InputError when it cannot be written.
  explicit TumWriter(const std::filesystem::path& dir);
  void Write(const RgbdFrame& frame);
  void Finish();
  long frames_written() const { return static_cast<long>(stamps_.size()); }

 private:
  std::filesystem::path dir_;
  std::vector<Timestamp> stamps_;
  Trajectory poses_;
  bool all_posed_ = true;
  std::optional<CameraIntrinsics> intrinsics_;
};

// Copies up to `max_frames` (0 = all) frames of `source` into a TUM log; returns the count.
long RecordTum(RgbdSource& source, const std::filesystem::path& dir, long max_frames = 0);

}  // namespace sensors
