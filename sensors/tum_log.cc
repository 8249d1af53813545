#include "sensors/tum_log.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <tuple>

#include <opencv2/imgcodecs.hpp>

#include "sensors/record.h"
#include "common/atomic_file.h"
#include "common/error.h"
#include "common/num.h"
#include "sensors/depth_io.h"

namespace sensors {
namespace {

Timestamp Seconds(double s) { return Timestamp(static_cast<int64_t>(std::llround(s * 1e9))); }

CameraIntrinsics TumDefaultIntrinsics() {
  CameraIntrinsics k;
  k.width = 640;
  k.height = 480;
  k.fx = k.fy = 525.0;
  k.cx = 319.5;
  k.cy = 239.5;
  return k;
}

// depth_scale.txt: the first line that is not blank or a comment holds one number > 0.
double ReadDepthScaleTxt(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw wf::InputError(path.string() + ": cannot be read");
  std::string line;
  for (int line_no = 1; std::getline(in, line); ++line_no) {
    const size_t first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos || line[first] == '#') continue;
    std::istringstream f(line);
    double units = 0;
    std::string extra;
    const std::string where = path.string() + ":" + std::to_string(line_no);
    if (!(f >> units) || (f >> extra)) {
      throw wf::InputError(where + ": expected one number, depth units per metre");
    }
    return CheckDepthUnitsPerM(units, where + ": depth_units_per_m");
  }
  throw wf::InputError(path.string() + ": no depth units per metre line");
}

}  // namespace

double CheckDepthUnitsPerM(double units_per_m, const std::string& name) {
  if (!(units_per_m > 0 && units_per_m <= kMaxDepthUnitsPerM)) {
    throw wf::InputError(name + " = " + wf::Num(units_per_m) + ": must be in (0, " + wf::Num(kMaxDepthUnitsPerM) +
                         "] depth units per metre (1000 for millimetres)");
  }
  return units_per_m;
}

void TumLogOptions::Validate() const {
  if (!(max_association_dt_s > 0 && max_association_dt_s <= 1)) {
    throw wf::InputError("tum.max_association_dt_s = " + std::to_string(max_association_dt_s) +
                         ": must be in (0, 1]");
  }
  if (!(max_groundtruth_gap_s > 0 && max_groundtruth_gap_s <= 10)) {
    throw wf::InputError("tum.max_groundtruth_gap_s = " + std::to_string(max_groundtruth_gap_s) +
                         ": must be in (0, 10]");
  }
  if (max_frames < 0) {
    throw wf::InputError("tum.max_frames = " + std::to_string(max_frames) + ": must be >= 0");
  }
  if (intrinsics) intrinsics->Validate("tum.intrinsics");
  if (depth_units_per_m) CheckDepthUnitsPerM(*depth_units_per_m, "tum.depth_units_per_m");
}

CameraIntrinsics ReadTumIntrinsics(std::istream& in, const std::string& source) {
  return ReadIntrinsicsLine(in, source);
}

std::vector<TumListEntry> ReadTumList(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw wf::InputError(path.string() + ": list file not found or unreadable");
  return ReadTumList(in, path.string());
}

std::vector<TumListEntry> ReadTumList(std::istream& in, const std::string& source) {
  std::vector<TumListEntry> out;
  std::string line;
  for (int line_no = 1; std::getline(in, line); ++line_no) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const size_t first = line.find_first_not_of(" \t");
    if (first == std::string::npos || line[first] == '#') continue;
    const std::string where = source + ":" + std::to_string(line_no);
    std::istringstream f(line);
    std::string stamp, file, extra;
    if (!(f >> stamp >> file) || (f >> extra)) {
      throw wf::InputError(where + ": expected `timestamp filename`");
    }
    TumListEntry e{ParseTumTimestamp(stamp, where), file, line_no};
    if (!out.empty() && e.t <= out.back().t) {
      throw wf::InputError(where + ": timestamp " + stamp + " is not after the previous line's");
    }
    out.push_back(std::move(e));
  }
  return out;
}

std::vector<std::pair<size_t, size_t>> AssociateTimestamps(const std::vector<Timestamp>& a,
                                                           const std::vector<Timestamp>& b,
                                                           Timestamp max_dt) {
  // Candidate pairs via a sorted copy of b (a window search), then the greedy pass of associate.py.
  std::vector<size_t> b_order(b.size());
  for (size_t j = 0; j < b.size(); ++j) b_order[j] = j;
  std::sort(b_order.begin(), b_order.end(), [&](size_t x, size_t y) { return b[x] < b[y]; });
  std::vector<std::tuple<Timestamp, size_t, size_t>> candidates;
  for (size_t i = 0; i < a.size(); ++i) {
    auto lo = std::lower_bound(b_order.begin(), b_order.end(), a[i] - max_dt,
                               [&](size_t j, Timestamp t) { return b[j] <= t; });
    for (auto it = lo; it != b_order.end() && b[*it] < a[i] + max_dt; ++it) {
      const Timestamp d = a[i] > b[*it] ? a[i] - b[*it] : b[*it] - a[i];
      if (d < max_dt) candidates.emplace_back(d, i, *it);
    }
  }
  std::sort(candidates.begin(), candidates.end());
  std::vector<char> used_a(a.size(), 0), used_b(b.size(), 0);
  std::vector<std::pair<size_t, size_t>> out;
  for (const auto& [d, i, j] : candidates) {
    if (used_a[i] || used_b[j]) continue;
    used_a[i] = used_b[j] = 1;
    out.emplace_back(i, j);
  }
  std::sort(out.begin(), out.end());
  return out;
}

TumSource::TumSource(const std::filesystem::path& dir, const TumLogOptions& options)
    : dir_(dir), options_(options) {
  options_.Validate();
  if (!std::filesystem::is_directory(dir_)) {
    throw wf::InputError(dir_.string() + ": TUM log folder not found");
  }
  if (options_.intrinsics) {
    intrinsics_ = *options_.intrinsics;
  } else if (std::filesystem::exists(dir_ / "intrinsics.txt")) {
    std::ifstream in(dir_ / "intrinsics.txt");
    if (!in) throw wf::InputError((dir_ / "intrinsics.txt").string() + ": cannot be read");
    intrinsics_ = ReadTumIntrinsics(in, (dir_ / "intrinsics.txt").string());
  } else {
    intrinsics_ = TumDefaultIntrinsics();
  }
  if (options_.depth_units_per_m) {
    depth_units_per_m_ = *options_.depth_units_per_m;
    depth_scale_declared_ = true;
  } else if (std::filesystem::exists(dir_ / "depth_scale.txt")) {
    depth_units_per_m_ = ReadDepthScaleTxt(dir_ / "depth_scale.txt");
    depth_scale_declared_ = true;
  }
  rgb_ = ReadTumList(dir_ / "rgb.txt");
  depth_ = ReadTumList(dir_ / "depth.txt");
  for (const auto* list : {&rgb_, &depth_}) {
    const std::string list_name = list == &rgb_ ? "rgb.txt" : "depth.txt";
    for (const TumListEntry& e : *list) {
      if (!std::filesystem::is_regular_file(dir_ / e.file)) {
        throw wf::InputError((dir_ / list_name).string() + ":" + std::to_string(e.line) + ": " +
                             e.file + " not found");
      }
    }
  }
  std::vector<Timestamp> ta, tb;
  for (const auto& e : rgb_) ta.push_back(e.t);
  for (const auto& e : depth_) tb.push_back(e.t);
  pairs_ = AssociateTimestamps(ta, tb, Seconds(options_.max_association_dt_s));
  if (options_.max_frames > 0 && static_cast<long>(pairs_.size()) > options_.max_frames) {
    pairs_.resize(options_.max_frames);
  }
  if (std::filesystem::exists(dir_ / "groundtruth.txt")) {
    groundtruth_ = ReadTumTrajectory(dir_ / "groundtruth.txt");
  }
}

std::optional<RgbdFrame> TumSource::DoNext() {
  if (next_ >= pairs_.size()) return std::nullopt;
  const TumListEntry& re = rgb_[pairs_[next_].first];
  const TumListEntry& de = depth_[pairs_[next_].second];
  const std::string rgb_where = (dir_ / "rgb.txt").string() + ":" + std::to_string(re.line) + ": ";
  const std::string depth_where =
      (dir_ / "depth.txt").string() + ":" + std::to_string(de.line) + ": ";
  RgbdFrame f;
  f.timestamp = re.t;
  if (de.t != re.t) f.depth_timestamp = de.t;
  f.intrinsics = intrinsics_;
  try {
    f.rgb = ReadRgbImage(dir_ / re.file);
  } catch (const wf::InputError& e) {
    throw wf::InputError(rgb_where + e.what());
  }
  try {
    f.depth_m = ReadDepthPng(dir_ / de.file, depth_units_per_m_);
  } catch (const wf::InputError& e) {
    throw wf::InputError(depth_where + e.what());
  }
  auto size_check = [&](const cv::Mat& m, const std::string& where, const std::string& file) {
    if (m.cols != intrinsics_.width || m.rows != intrinsics_.height) {
      throw wf::InputError(where + file + " is " + std::to_string(m.cols) + "x" +
                           std::to_string(m.rows) + ", expected " +
                           std::to_string(intrinsics_.width) + "x" +
                           std::to_string(intrinsics_.height));
    }
  };
  size_check(f.rgb, rgb_where, re.file);
  size_check(f.depth_m, depth_where, de.file);
  if (!groundtruth_.empty()) {
    f.T_world_camera = InterpolatePose(groundtruth_, f.timestamp, Seconds(options_.max_groundtruth_gap_s));
  }
  ++next_;
  return f;
}

TumWriter::TumWriter(const std::filesystem::path& dir) : dir_(dir) {
  wf::EnsureWritableDirectory(dir_);
  wf::EnsureWritableDirectory(dir_ / "rgb");
  wf::EnsureWritableDirectory(dir_ / "depth");
}

void TumWriter::Write(const RgbdFrame& frame) {
  if (!stamps_.empty() && frame.timestamp <= stamps_.back()) {
    throw wf::InputError(dir_.string() + ": frame timestamps must increase to be written as TUM (" +
                         FormatTumTimestamp(frame.timestamp) + " after " +
                         FormatTumTimestamp(stamps_.back()) + ")");
  }
  if (frame.timestamp < Timestamp(0)) throw wf::InputError(dir_.string() + ": negative timestamp");
  const std::string stamp = FormatTumTimestamp(frame.timestamp);
  WriteRgbPng(dir_ / "rgb" / (stamp + ".png"), frame.rgb);
  WriteDepthPng(dir_ / "depth" / (stamp + ".png"), frame.depth_m, DepthScale::kTum);
  stamps_.push_back(frame.timestamp);
  if (frame.T_world_camera) {
    poses_.push_back({frame.timestamp, *frame.T_world_camera});
  } else {
    all_posed_ = false;
  }
  if (!intrinsics_) intrinsics_ = frame.intrinsics;
}

void TumWriter::Finish() {
  std::ostringstream rgb, depth, assoc;
  rgb << "# color images\n# written by wayfinder\n# timestamp filename\n";
  depth << "# depth maps (16-bit PNG, metres = value / 5000)\n# written by wayfinder\n"
           "# timestamp filename\n";
  for (Timestamp t : stamps_) {
    const std::string s = FormatTumTimestamp(t);
    rgb << s << " rgb/" << s << ".png\n";
    depth << s << " depth/" << s << ".png\n";
    assoc << s << " rgb/" << s << ".png " << s << " depth/" << s << ".png\n";
  }
  if (intrinsics_) {
    char buf[256];
    std::snprintf(buf, sizeof buf, "# width height fx fy cx cy\n%d %d %.17g %.17g %.17g %.17g\n",
                  intrinsics_->width, intrinsics_->height, intrinsics_->fx, intrinsics_->fy,
                  intrinsics_->cx, intrinsics_->cy);
    wf::WriteFileAtomically(dir_ / "intrinsics.txt", std::string(buf));
  }
  if (all_posed_ && !poses_.empty()) {
    WriteTumTrajectory(dir_ / "groundtruth.txt", poses_, "ground truth trajectory (wayfinder)");
  }
  wf::WriteFileAtomically(dir_ / "depth.txt", depth.str());
  wf::WriteFileAtomically(dir_ / "associations.txt", assoc.str());
  wf::WriteFileAtomically(dir_ / "rgb.txt", rgb.str());  // last: its presence marks a complete log
}

long RecordTum(RgbdSource& source, const std::filesystem::path& dir, long max_frames) {
  TumWriter writer(dir);
  return RecordInto(source, writer, max_frames);
}

}  // namespace sensors
