// Kinect v1 raw depth, its calibration, and libfreenect's "fakenect" dump format.
//
// Raw depth is the device's 11-bit disparity code (FREENECT_DEPTH_11BIT), 2047 = no reading. It is
// converted to metres with the OpenKinect wiki's fit: z = 1 / (raw * -0.0030711016 + 3.3309495161)
// (the OpenKinect wiki's "official" first-order fit), valid for raw < 1084; other codes are no
// reading. (The other common fit, 0.1236 * tan(raw / 2842.5 + 1.1863) m, differs by up to 6 % over
// 0.4-4 m: both were fitted to single devices; the device-specific registration mode would be better.)
//
// A fakenect dump folder holds INDEX.txt (one file name per line, played in that order) and files named
// `<type>-<unix_time_s>-<device_ticks>.<ext>`: r-*.ppm (P6 640x480 RGB), d-*.pgm (a header
// "P5 640 480 65535" followed by RAW 16-bit LITTLE-endian 11-bit codes: not a valid big-endian PGM),
// a-*.dump (12-byte freenect_raw_tilt_state). Device ticks run at 60 MHz (kKinectTicksPerSecond).
#pragma once

#include <cstdint>
#include <filesystem>
#include <istream>
#include <optional>
#include <string>
#include <vector>

#include "sensors/rgbd_source.h"

namespace sensors {

constexpr int kKinectRawNoReading = 2047;
constexpr double kKinectTicksPerSecond = 60e6;

// 0 for 2047 and codes outside the fit's range.
float KinectRawToMetres(uint16_t raw);
// Inverse of KinectRawToMetres, rounded to the nearest code; 2047 for 0 and depths beyond the codes.
uint16_t MetresToKinectRaw(float depth_m);

// A typical Kinect v1 calibration (Nicolas Burrus' published values for one device): IR (depth) camera
// and colour camera intrinsics at 640x480 and the IR-to-colour extrinsics.
CameraIntrinsics KinectDepthIntrinsics();
CameraIntrinsics KinectRgbIntrinsics();
Eigen::Isometry3d KinectT_rgb_depth();

// Depth (metres, IR camera, CV_32FC1 640x480) re-projected into the colour camera: the nearest depth wins
// where several IR pixels land on one colour pixel. `out` is reused when its size and type fit.
void RegisterKinectDepthToRgb(const cv::Mat& depth_ir_m, cv::Mat& out);

// The camera a dump written by FakenectWriter declares (wayfinder_camera.txt: `width height fx fy cx
// cy`; its depth is already registered), or std::nullopt for a device dump.
std::optional<CameraIntrinsics> ReadFakenectCameraFile(const std::filesystem::path& dir);
// The same from a stream: ReadIntrinsicsLine (camera_intrinsics.h), whose messages name `source:line`.
CameraIntrinsics ReadFakenectCamera(std::istream& in, const std::string& source);

// One entry of INDEX.txt.
struct FakenectIndexEntry {
  char type = 0;           // 'r', 'd' or 'a'
  Timestamp unix_time{0};  // since the Unix epoch (exact)
  uint32_t ticks = 0;      // device clock
  std::string file;
  int line = 0;
};
// Throws wf::InputError naming INDEX.txt:line for a malformed name or a unix time going backwards.
std::vector<FakenectIndexEntry> ReadFakenectIndex(const std::filesystem::path& dir);
// The same from a stream; messages name `source:line`.
std::vector<FakenectIndexEntry> ReadFakenectIndex(std::istream& in, const std::string& source);
// Reads a d-*.pgm (the trap format) to metres (IR camera); throws wf::InputError naming the file for a
// wrong header, size or truncated payload. `raw_out`, when given, receives the codes (CV_16UC1).
cv::Mat ReadFakenectDepth(const std::filesystem::path& path, cv::Mat* raw_out = nullptr);
// Reads an r-*.ppm (P6 640x480 maxval 255) as R, G, B.
cv::Mat ReadFakenectRgb(const std::filesystem::path& path);

struct FakenectDumpOptions {
  // Frames' intrinsics; when unset, wayfinder_camera.txt in the dump (already registered depth), else the
  // Kinect colour camera with depth registered by RegisterKinectDepthToRgb.
  std::optional<CameraIntrinsics> intrinsics;
  long max_frames = 0;  // 0 = all
};

// Reads a dump directly (no libfreenect): one frame per depth file, paired with the latest RGB file
// before it in INDEX order (depth files before the first RGB are skipped), the same pairing as
// FreenectSource. Timestamps: the depth file's unix time. Checks INDEX and that files exist on
// construction.
class FakenectDumpSource : public RgbdSource {
 public:
  explicit FakenectDumpSource(const std::filesystem::path& dir, const FakenectDumpOptions& options = {});
  std::string name() const override { return "fakenect:" + dir_.string(); }
  CameraIntrinsics intrinsics() const override { return intrinsics_; }
  size_t frame_count() const { return pairs_.size(); }

 private:
  std::optional<RgbdFrame> DoNext() override;

  std::filesystem::path dir_;
  CameraIntrinsics intrinsics_;
  bool register_ = true;
  std::vector<FakenectIndexEntry> index_;
  std::vector<std::pair<size_t, size_t>> pairs_;  // (depth entry, rgb entry)
  size_t next_ = 0;
  cv::Mat registered_;
};

// Writes frames (640x480 only: fakenect's modes) as a fakenect dump that libfreenect's fakenect replays:
// per frame r-, d-, a- files (depth converted to raw codes as-is: a simulated frame's depth stays
// registered to its RGB, and wayfinder_camera.txt says so). Device ticks = timestamp * 60 MHz. The
// accelerometer record holds gravity from T_world_camera (world z up) when the frame has a pose, else
// level. INDEX.txt is written by Finish().
class FakenectWriter {
 public:
  explicit FakenectWriter(const std::filesystem::path& dir);
  void Write(const RgbdFrame& frame);
  void Finish();
  long frames_written() const { return frames_; }

 private:
  std::filesystem::path dir_;
  std::vector<std::string> index_;
  std::optional<CameraIntrinsics> intrinsics_;
  long frames_ = 0;
  std::optional<Timestamp> last_;
};

long RecordFakenect(RgbdSource& source, const std::filesystem::path& dir, long max_frames = 0);

}  // namespace sensors
