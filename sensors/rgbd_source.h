// The interface every RGB-D stream implements: the simulator, recorded logs, the live Kinect.
//
// The navigation stack sees only this. `Next()` checks each frame that a backend produces against the
// contract below, once, here, so that no backend can hand out a half-filled or mislabelled frame.
// Not thread-safe: one consumer calls Next().
#pragma once

#include <optional>
#include <string>

#include "sensors/rgbd_frame.h"

namespace sensors {

class RgbdSource {
 public:
  virtual ~RgbdSource() = default;

  // The next frame, or std::nullopt at the end of the stream. Every frame returned has
  //  - rgb CV_8UC3 and depth_m CV_32FC1, both intrinsics().height x intrinsics().width,
  //  - depth finite and >= 0 (0 = no reading),
  //  - intrinsics equal to intrinsics(),
  //  - a timestamp not earlier than the previous frame's.
  // Throws wf::InputError (naming the source) when the backend's data break that contract, and
  // whatever the backend throws for unreadable input.
  std::optional<RgbdFrame> Next();

  // A short human-readable name: "sim:corridor", "tum:/data/fr1_xyz", "kinect:0".
  virtual std::string name() const = 0;
  virtual CameraIntrinsics intrinsics() const = 0;

 private:
  virtual std::optional<RgbdFrame> DoNext() = 0;

  std::optional<Timestamp> last_timestamp_;
};

}  // namespace sensors
