// Opening any RgbdSource from a command-line spec (the composition root knows every backend):
//   sim:WORLD.xml:CAMERA   the MuJoCo world rendered from an MJCF camera (EGL)
//   tum:DIR                a TUM RGB-D log
//   fakenect:DIR           a fakenect dump read directly (no libfreenect)
//   kinect[:N]             the live Kinect v1 through libfreenect (or fakenect via LD_LIBRARY_PATH)
//   openni2[:URI|FILE]     an OpenNI2 device (live path untested here) or an .oni recording
//   oni:FILE               an .oni recording played through OpenNI2 (must exist)
// A bare DIR is taken as tum: when it holds rgb.txt and as fakenect: when it holds INDEX.txt; a bare
// FILE.oni as oni:FILE.oni.
#pragma once

#include <memory>
#include <string>

#include "sensors/rgbd_source.h"

namespace scenarios {

struct SourceSpecOptions {
  long max_frames = 0;   // 0 = the source's own end (sim and kinect: endless)
  double rate_hz = 30.0; // sim only
  // fakenect: dumps of a device give the IR camera's own depth (not registered to RGB; frames then
  // carry the Kinect depth intrinsics): what a statistics tool should look at.
  bool fakenect_native_depth = false;
};

// Throws wf::InputError for an unknown or malformed spec (listing the forms above).
std::unique_ptr<sensors::RgbdSource> OpenSource(const std::string& spec,
                                                const SourceSpecOptions& options = {});

}  // namespace scenarios
