#include "sensors/fakenect.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>
#include <sstream>

#include "sensors/record.h"
#include "common/atomic_file.h"
#include "common/error.h"
#include "sensors/trajectory.h"

namespace sensors {
namespace {

constexpr double kRawA = -0.0030711016, kRawB = 3.3309495161;
constexpr int kWidth = 640, kHeight = 480;

std::vector<unsigned char> ReadAll(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw wf::InputError(path.string() + ": file not found or unreadable");
  return std::vector<unsigned char>((std::istreambuf_iterator<char>(in)),
                                    std::istreambuf_iterator<char>());
}

// The payload after a one-line "P5 640 480 65535" / "P6 640 480 255" header, as fakenect reads it.
const unsigned char* Payload(const std::vector<unsigned char>& bytes, const std::filesystem::path& path,
                             const char* magic, int maxval, size_t payload_bytes) {
  const auto nl = std::find(bytes.begin(), bytes.end(), '\n');
  if (nl == bytes.end()) throw wf::InputError(path.string() + ": no header line");
  std::istringstream header(std::string(bytes.begin(), nl));
  std::string m;
  int w = 0, h = 0, mv = 0;
  if (!(header >> m >> w >> h >> mv) || m != magic || mv != maxval) {
    throw wf::InputError(path.string() + ": header is not `" + magic + " 640 480 " +
                         std::to_string(maxval) + "`");
  }
  if (w != kWidth || h != kHeight) {
    throw wf::InputError(path.string() + ": image is " + std::to_string(w) + "x" + std::to_string(h) +
                         ", expected 640x480");
  }
  const size_t offset = static_cast<size_t>(nl - bytes.begin()) + 1;
  if (bytes.size() - offset < payload_bytes) {
    throw wf::InputError(path.string() + ": truncated: " + std::to_string(bytes.size() - offset) +
                         " payload bytes, expected " + std::to_string(payload_bytes));
  }
  return bytes.data() + offset;
}

std::string Header(char type, Timestamp t, uint32_t ticks, const char* ext) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "%c-%s-%u.%s", type, FormatTumTimestamp(t).c_str(), ticks, ext);
  return buf;
}

}  // namespace

float KinectRawToMetres(uint16_t raw) {
  if (raw >= kKinectRawNoReading) return 0.0f;
  const double denom = raw * kRawA + kRawB;
  return denom > 0 ? static_cast<float>(1.0 / denom) : 0.0f;
}

uint16_t MetresToKinectRaw(float depth_m) {
  if (!(depth_m > 0) || !std::isfinite(depth_m)) return kKinectRawNoReading;
  const double raw = std::round((1.0 / depth_m - kRawB) / kRawA);
  if (raw < 0 || raw >= 1084) return kKinectRawNoReading;
  return static_cast<uint16_t>(raw);
}

CameraIntrinsics KinectDepthIntrinsics() {
  CameraIntrinsics k;
  k.fx = 5.9421434211923247e+02;
  k.fy = 5.9104053696870778e+02;
  k.cx = 3.3930780975300314e+02;
  k.cy = 2.4273913761751615e+02;
  return k;
}

CameraIntrinsics KinectRgbIntrinsics() {
  CameraIntrinsics k;
  k.fx = 5.2921508098293293e+02;
  k.fy = 5.2556393630057437e+02;
  k.cx = 3.2894272028759258e+02;
  k.cy = 2.6748068171871557e+02;
  return k;
}

Eigen::Isometry3d KinectT_rgb_depth() {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() << 9.9984628826577793e-01, 1.2635359098409581e-03, -1.7487233004436643e-02,
      -1.4779096108364480e-03, 9.9992385683542895e-01, -1.2251380107679535e-02,
      1.7470421412464927e-02, 1.2275341476520762e-02, 9.9977202419716948e-01;
  T.translation() << 1.9985242312092553e-02, -7.4423738761617583e-04, -1.0916736334336222e-02;
  return T;
}

/* Forward warp with a z-buffer: each IR pixel is back-projected, moved into the colour camera and
   splatted on its nearest colour pixel. */
void RegisterKinectDepthToRgb(const cv::Mat& depth_ir_m, cv::Mat& out) {
  WF_DEMAND(depth_ir_m.type() == CV_32FC1);
  const CameraIntrinsics d = KinectDepthIntrinsics(), c = KinectRgbIntrinsics();
  const Eigen::Matrix3f R = KinectT_rgb_depth().linear().cast<float>();
  const Eigen::Vector3f t = KinectT_rgb_depth().translation().cast<float>();
  out.create(depth_ir_m.rows, depth_ir_m.cols, CV_32FC1);
  out.setTo(cv::Scalar(std::numeric_limits<float>::infinity()));
  const float ifx = 1.0f / d.fx, ify = 1.0f / d.fy;
  for (int v = 0; v < depth_ir_m.rows; ++v) {
    const float* z_row = depth_ir_m.ptr<float>(v);
    const float y = (v - static_cast<float>(d.cy)) * ify;
    for (int u = 0; u < depth_ir_m.cols; ++u) {
      const float z = z_row[u];
      if (!(z > 0)) continue;
      const Eigen::Vector3f p(((u - static_cast<float>(d.cx)) * ifx) * z, y * z, z);
      const Eigen::Vector3f q = R * p + t;
      if (q.z() <= 0) continue;
      const int uc = static_cast<int>(std::lround(c.fx * q.x() / q.z() + c.cx));
      const int vc = static_cast<int>(std::lround(c.fy * q.y() / q.z() + c.cy));
      if (uc < 0 || vc < 0 || uc >= out.cols || vc >= out.rows) continue;
      float& dst = out.at<float>(vc, uc);
      if (q.z() < dst) dst = q.z();
    }
  }
  for (int v = 0; v < out.rows; ++v) {
    float* row = out.ptr<float>(v);
    for (int u = 0; u < out.cols; ++u) {
      if (std::isinf(row[u])) row[u] = 0.0f;
    }
  }
}

std::optional<CameraIntrinsics> ReadFakenectCameraFile(const std::filesystem::path& dir) {
  const std::filesystem::path path = dir / "wayfinder_camera.txt";
  if (!std::filesystem::exists(path)) return std::nullopt;
  std::ifstream in(path);
  if (!in) throw wf::InputError(path.string() + ": cannot be read");
  return ReadFakenectCamera(in, path.string());
}

CameraIntrinsics ReadFakenectCamera(std::istream& in, const std::string& source) {
  return ReadIntrinsicsLine(in, source);
}

std::vector<FakenectIndexEntry> ReadFakenectIndex(const std::filesystem::path& dir) {
  const std::filesystem::path path = dir / "INDEX.txt";
  std::ifstream in(path);
  if (!in) throw wf::InputError(path.string() + ": fakenect INDEX.txt not found");
  return ReadFakenectIndex(in, path.string());
}

std::vector<FakenectIndexEntry> ReadFakenectIndex(std::istream& in, const std::string& source) {
  std::vector<FakenectIndexEntry> out;
  std::string line;
  for (int line_no = 1; std::getline(in, line); ++line_no) {
    while (!line.empty() && (line.back() == '\r' || line.back() == ' ' || line.back() == '\t')) line.pop_back();
    if (line.empty()) continue;
    const std::string where = source + ":" + std::to_string(line_no);
    // A dump's file names are printable and have no spaces (fakenect writes <type>-<time>-<ticks>.<ext>).
    if (std::any_of(line.begin(), line.end(), [](char c) { return static_cast<unsigned char>(c) <= ' ' || c == 0x7f; })) {
      throw wf::InputError(where + ": the file name has a space or control character (expected "
                           "`<r|d|a>-<unix time>-<ticks>.<ext>`)");
    }
    // <type>-<unix_time>-<ticks>.<ext>
    const size_t d1 = line.find('-'), d2 = line.find('-', d1 + 1), dot = line.rfind('.');
    if (line.size() < 3 || d1 != 1 || d2 == std::string::npos || dot == std::string::npos ||
        dot < d2 || (line[0] != 'r' && line[0] != 'd' && line[0] != 'a')) {
      throw wf::InputError(where + ": \"" + line + "\" is not `<r|d|a>-<unix time>-<ticks>.<ext>`");
    }
    FakenectIndexEntry e;
    e.type = line[0];
    e.unix_time = ParseTumTimestamp(line.substr(d1 + 1, d2 - d1 - 1), where);
    const std::string ticks = line.substr(d2 + 1, dot - d2 - 1);
    if (ticks.empty() || ticks.find_first_not_of("0123456789") != std::string::npos ||
        ticks.size() > 10 || std::stoull(ticks) > 0xffffffffULL) {
      throw wf::InputError(where + ": device ticks \"" + ticks + "\" are not a 32-bit number");
    }
    e.ticks = static_cast<uint32_t>(std::stoull(ticks));
    e.file = line;
    e.line = line_no;
    if (!out.empty() && e.unix_time < out.back().unix_time) {
      throw wf::InputError(where + ": unix time goes backwards");
    }
    out.push_back(std::move(e));
  }
  return out;
}

cv::Mat ReadFakenectDepth(const std::filesystem::path& path, cv::Mat* raw_out) {
  const std::vector<unsigned char> bytes = ReadAll(path);
  const unsigned char* p = Payload(bytes, path, "P5", 65535, kWidth * kHeight * 2);
  cv::Mat depth(kHeight, kWidth, CV_32FC1);
  cv::Mat raw;
  if (raw_out) raw.create(kHeight, kWidth, CV_16UC1);
  for (int v = 0; v < kHeight; ++v) {
    float* row = depth.ptr<float>(v);
    for (int u = 0; u < kWidth; ++u, p += 2) {
      const uint16_t code = static_cast<uint16_t>(p[0] | (p[1] << 8));  // little-endian: the trap
      row[u] = KinectRawToMetres(code);
      if (raw_out) raw.at<uint16_t>(v, u) = code;
    }
  }
  if (raw_out) *raw_out = raw;
  return depth;
}

cv::Mat ReadFakenectRgb(const std::filesystem::path& path) {
  const std::vector<unsigned char> bytes = ReadAll(path);
  const unsigned char* p = Payload(bytes, path, "P6", 255, kWidth * kHeight * 3);
  cv::Mat rgb(kHeight, kWidth, CV_8UC3);
  std::memcpy(rgb.data, p, kWidth * kHeight * 3);
  return rgb;
}

FakenectDumpSource::FakenectDumpSource(const std::filesystem::path& dir,
                                       const FakenectDumpOptions& options)
    : dir_(dir) {
  if (options.max_frames < 0) throw wf::InputError("fakenect.max_frames: must be >= 0");
  if (!std::filesystem::is_directory(dir_)) {
    throw wf::InputError(dir_.string() + ": fakenect dump folder not found");
  }
  std::optional<CameraIntrinsics> declared = ReadFakenectCameraFile(dir_);
  if (options.intrinsics) {
    intrinsics_ = *options.intrinsics;
    register_ = false;
  } else if (declared) {
    intrinsics_ = *declared;
    register_ = false;
  } else {
    intrinsics_ = KinectRgbIntrinsics();
  }
  if (intrinsics_.width != kWidth || intrinsics_.height != kHeight) {
    throw wf::InputError(dir_.string() + ": fakenect frames are 640x480, intrinsics say " +
                         std::to_string(intrinsics_.width) + "x" + std::to_string(intrinsics_.height));
  }
  index_ = ReadFakenectIndex(dir_);
  std::optional<size_t> last_rgb;
  for (size_t i = 0; i < index_.size(); ++i) {
    const FakenectIndexEntry& e = index_[i];
    if (!std::filesystem::is_regular_file(dir_ / e.file)) {
      throw wf::InputError((dir_ / "INDEX.txt").string() + ":" + std::to_string(e.line) + ": " +
                           e.file + " not found");
    }
    if (e.type == 'r') last_rgb = i;
    if (e.type == 'd' && last_rgb) pairs_.emplace_back(i, *last_rgb);
  }
  if (options.max_frames > 0 && static_cast<long>(pairs_.size()) > options.max_frames) {
    pairs_.resize(options.max_frames);
  }
}

std::optional<RgbdFrame> FakenectDumpSource::DoNext() {
  if (next_ >= pairs_.size()) return std::nullopt;
  const FakenectIndexEntry& d = index_[pairs_[next_].first];
  const FakenectIndexEntry& r = index_[pairs_[next_].second];
  auto where = [&](const FakenectIndexEntry& e) {
    return (dir_ / "INDEX.txt").string() + ":" + std::to_string(e.line) + ": ";
  };
  RgbdFrame f;
  f.timestamp = d.unix_time;
  f.intrinsics = intrinsics_;
  try {
    f.rgb = ReadFakenectRgb(dir_ / r.file);
  } catch (const wf::InputError& e) {
    throw wf::InputError(where(r) + e.what());
  }
  try {
    cv::Mat depth = ReadFakenectDepth(dir_ / d.file);
    if (register_) {
      RegisterKinectDepthToRgb(depth, registered_);
      f.depth_m = registered_.clone();
    } else {
      f.depth_m = depth;
    }
  } catch (const wf::InputError& e) {
    throw wf::InputError(where(d) + e.what());
  }
  ++next_;
  return f;
}

FakenectWriter::FakenectWriter(const std::filesystem::path& dir) : dir_(dir) {
  wf::EnsureWritableDirectory(dir_);
}

void FakenectWriter::Write(const RgbdFrame& frame) {
  if (frame.rgb.cols != kWidth || frame.rgb.rows != kHeight || frame.depth_m.cols != kWidth ||
      frame.depth_m.rows != kHeight) {
    throw wf::InputError(dir_.string() + ": fakenect dumps hold 640x480 frames, got " +
                         std::to_string(frame.depth_m.cols) + "x" +
                         std::to_string(frame.depth_m.rows));
  }
  if (last_ && frame.timestamp <= *last_) {
    throw wf::InputError(dir_.string() + ": frame timestamps must increase");
  }
  last_ = frame.timestamp;
  if (!intrinsics_) intrinsics_ = frame.intrinsics;
  const uint32_t ticks = static_cast<uint32_t>(
      static_cast<uint64_t>(std::llround(frame.timestamp.count() * 1e-9 * kKinectTicksPerSecond)) &
      0xffffffffULL);

  const std::string rgb_name = Header('r', frame.timestamp, ticks, "ppm");
  std::string rgb_bytes = "P6 640 480 255\n";
  rgb_bytes.append(reinterpret_cast<const char*>(frame.rgb.isContinuous() ? frame.rgb.data
                                                                          : frame.rgb.clone().data),
                   kWidth * kHeight * 3);
  wf::WriteFileAtomically(dir_ / rgb_name, rgb_bytes);

  const std::string depth_name = Header('d', frame.timestamp, ticks, "pgm");
  std::string depth_bytes = "P5 640 480 65535\n";
  depth_bytes.reserve(depth_bytes.size() + kWidth * kHeight * 2);
  for (int v = 0; v < kHeight; ++v) {
    const float* row = frame.depth_m.ptr<float>(v);
    for (int u = 0; u < kWidth; ++u) {
      const uint16_t code = MetresToKinectRaw(row[u]);
      depth_bytes.push_back(static_cast<char>(code & 0xff));  // little-endian, as fakenect-record
      depth_bytes.push_back(static_cast<char>(code >> 8));
    }
  }
  wf::WriteFileAtomically(dir_ / depth_name, depth_bytes);

  // freenect_raw_tilt_state: int16 accel x, y, z (819 counts per g), int8 tilt angle (half degrees),
  // pad, int32 tilt status.
  Eigen::Vector3d gravity_camera(0, 1, 0);
  if (frame.T_world_camera) {
    gravity_camera = frame.T_world_camera->rotation().transpose() * Eigen::Vector3d(0, 0, -1);
  }
  unsigned char accel[12] = {0};
  for (int i = 0; i < 3; ++i) {
    const int16_t c = static_cast<int16_t>(std::lround(819.0 * gravity_camera[i]));
    std::memcpy(accel + 2 * i, &c, 2);
  }
  const std::string accel_name = Header('a', frame.timestamp, ticks, "dump");
  wf::WriteFileAtomically(dir_ / accel_name, std::span<const unsigned char>(accel, 12));

  index_.push_back(rgb_name);
  index_.push_back(depth_name);
  index_.push_back(accel_name);
  ++frames_;
}

void FakenectWriter::Finish() {
  if (intrinsics_) {
    char buf[256];
    std::snprintf(buf, sizeof buf,
                  "# written by wayfinder: depth registered to RGB\n%d %d %.17g %.17g %.17g %.17g\n",
                  intrinsics_->width, intrinsics_->height, intrinsics_->fx, intrinsics_->fy,
                  intrinsics_->cx, intrinsics_->cy);
    wf::WriteFileAtomically(dir_ / "wayfinder_camera.txt", std::string(buf));
  }
  std::string index;
  for (const std::string& n : index_) index += n + "\n";
  wf::WriteFileAtomically(dir_ / "INDEX.txt", index);
}

long RecordFakenect(RgbdSource& source, const std::filesystem::path& dir, long max_frames) {
  FakenectWriter writer(dir);
  return RecordInto(source, writer, max_frames);
}

}  // namespace sensors
