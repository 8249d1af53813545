// Kinect v1 / Asus Xtion through OpenNI2, live or from an .oni recording.
//
// UNTESTED: no OpenNI2 device and no .oni file are available to this project's CI, so only the build is
// checked. Depth is read as PIXEL_FORMAT_DEPTH_1_MM registered to colour by the device
// (IMAGE_REGISTRATION_DEPTH_TO_COLOR), colour as RGB888, both 640x480; intrinsics from the colour
// stream's horizontal/vertical fields of view. A frame pairs each depth frame with the latest colour
// frame; timestamps are the depth frame's (microseconds from the device or recording). End of an .oni
// file ends the stream (playback does not loop). Errors: wf::EnvironmentError with OpenNI's message.
#pragma once

#include <memory>
#include <string>

#include "sensors/rgbd_source.h"

namespace sensors {

struct OpenNi2SourceOptions {
  std::string uri;  // "" = any device; a path ending in .oni = playback of that file
  long max_frames = 0;
};

class OpenNi2Source : public RgbdSource {
 public:
  explicit OpenNi2Source(const OpenNi2SourceOptions& options = {});
  ~OpenNi2Source() override;
  std::string name() const override;
  CameraIntrinsics intrinsics() const override;
  struct Impl;

 private:
  std::optional<RgbdFrame> DoNext() override;
  std::unique_ptr<Impl> impl_;
};

}  // namespace sensors
