// Kinect v1 / Asus Xtion through OpenNI2, live or from an .oni recording.
//
// Playback is tested through Debian's OpenNI2 (libOniFile) on recordings written by OniWriter
// (tests/sensors_backends/openni2_test.cc); the live path (no device here) is built, not run.
//
// Live: depth PIXEL_FORMAT_DEPTH_1_MM registered to colour by the device
// (IMAGE_REGISTRATION_DEPTH_TO_COLOR) when supported, colour RGB888, both 640x480.
// Playback: the recording's own modes (depth DEPTH_1_MM or DEPTH_100_UM, colour RGB888, equal sizes),
// played in OpenNI's "manual" speed (-1: a frame is read from the file only when this source asks for
// one, so playback is as fast as the consumer and no frame is dropped). The file is first walked by
// InspectOniFile, so a truncated or corrupt recording is an InputError naming the file and byte offset
// before OpenNI reads it. The stream ends after the depth stream's recorded frame count (OpenNI's
// repeat stays on, see the .cc: the source never asks for the replay).
//
// Each frame pairs a depth frame with the latest colour frame read before it (a recording written by
// OniWriter stores frame N's colour just before its depth, with the same timestamp; a frame that comes
// before any colour is skipped). Timestamps: the depth frame's, microseconds on the device's or the
// recording's clock. Intrinsics: from the colour stream's fields of view, principal point at the image
// centre ((W - 1) / 2, (H - 1) / 2): OpenNI does not carry one. Depth: millimetres / 1000, 0 = none.
//
// OpenNI opens a URI once per process and shares its player; each source on a recording therefore opens
// it under its own spelling of the path ("dir/./rec.oni"), so sources on one file play independently.
// Errors: wf::InputError for a recording that is missing, unreadable or not playable; wf::EnvironmentError
// with OpenNI's message for a device that cannot be opened or stops delivering. Not thread-safe.
#pragma once

#include <chrono>
#include <memory>
#include <string>

#include "sensors/rgbd_source.h"

namespace sensors {

struct OpenNi2SourceOptions {
  std::string uri;  // "" = any device; a file path = playback of that recording
  long max_frames = 0;  // 0 = until the recording ends (live: endless)
  // How long to wait for a frame before a live device counts as gone (or a recording as broken).
  std::chrono::milliseconds frame_timeout{2000};
};

class OpenNi2Source : public RgbdSource {
 public:
  explicit OpenNi2Source(const OpenNi2SourceOptions& options = {});
  ~OpenNi2Source() override;
  std::string name() const override;
  CameraIntrinsics intrinsics() const override;
  bool is_recording() const;
  // Recorded depth frames (playback), 0 live.
  long recorded_frames() const;
  struct Impl;

 private:
  std::optional<RgbdFrame> DoNext() override;
  std::unique_ptr<Impl> impl_;
};

}  // namespace sensors
