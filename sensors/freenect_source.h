// The live Kinect v1 through libfreenect (and, unchanged, libfreenect's replay library fakenect: run the
// program with LD_LIBRARY_PATH=/usr/lib/x86_64-linux-gnu/fakenect and FAKENECT_PATH=<dump>, e.g. via
// Debian's `fakenect` wrapper; the frames then take exactly this code path).
//
// Streams: RGB (FREENECT_VIDEO_RGB) and 11-bit depth (FREENECT_DEPTH_11BIT, converted to metres with
// KinectRawToMetres and, by default, registered to the colour camera with the Burrus calibration; see
// fakenect.h), both 640x480 at 30 Hz. A frame is emitted for each depth image once an RGB image has
// arrived, with the latest RGB. Timestamps: the depth image's device clock (60 MHz, unwrapped), from the
// first frame. The accelerometer gives gravity's direction in the camera frame (x right, y down,
// z forward; a level device reads (0, 1, 0); x and z signs follow libfreenect's axes and are unverified on
// hardware).
//
// Errors: no device -> wf::EnvironmentError ("kinect: no Kinect v1 found ..."); the device failing or
// unplugged mid-stream -> wf::EnvironmentError; Stop() ends the stream cleanly (Next() then returns
// std::nullopt). Not thread-safe; libfreenect callbacks run inside Next().
#pragma once

#include <memory>
#include <optional>

#include "sensors/rgbd_source.h"

namespace sensors {

struct FreenectSourceOptions {
  int device_index = 0;  // >= 0
  // Frames' intrinsics; when set, depth is NOT re-registered (for dumps of already registered frames,
  // see ReadFakenectCameraFile). Unset: Kinect colour intrinsics and Burrus registration.
  std::optional<CameraIntrinsics> intrinsics;
  long max_frames = 0;  // 0 = endless (fakenect loops its dump: set it for replays)
  double frame_timeout_s = 2.0;  // no frame for this long -> EnvironmentError, (0, 60]
  // For replays: libfreenect's fakenect (0.5.x) fails freenect_process_events at the end of its INDEX;
  // with this set, that ends the stream (std::nullopt) instead of raising EnvironmentError.
  bool event_error_ends_stream = false;
  void Validate() const;
};

class FreenectSource : public RgbdSource {
 public:
  explicit FreenectSource(const FreenectSourceOptions& options = {});
  ~FreenectSource() override;
  FreenectSource(const FreenectSource&) = delete;
  FreenectSource& operator=(const FreenectSource&) = delete;

  std::string name() const override;
  CameraIntrinsics intrinsics() const override;
  // Stops both streams and closes the device; idempotent.
  void Stop();
  // Gravity direction (unit vector) in the camera frame from the last accelerometer reading, and the
  // motor's tilt in degrees; std::nullopt before the first frame.
  std::optional<Eigen::Vector3d> gravity_camera() const;
  std::optional<double> tilt_deg() const;

  struct Impl;

 private:
  std::optional<RgbdFrame> DoNext() override;
  std::unique_ptr<Impl> impl_;
};

}  // namespace sensors
