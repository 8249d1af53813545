// Opening any RgbdSource from a command-line spec (the composition root knows every backend):
//   sim:WORLD.xml:CAMERA   the MuJoCo world rendered from an MJCF camera (EGL)
//   tum:DIR                a TUM RGB-D log
//   fakenect:DIR           a fakenect dump read directly (no libfreenect)
//   kinect[:N]             the live Kinect v1 through libfreenect (or fakenect via LD_LIBRARY_PATH)
//   openni2[:URI|FILE]     an OpenNI2 device (live path untested here) or an .oni recording
//   oni:FILE               an .oni recording played through OpenNI2 (must exist)
// A bare DIR is taken as tum: when it holds rgb.txt and as fakenect: when it holds INDEX.txt; a bare
// FILE.oni as oni:FILE.oni.
//
// Logs from other datasets: --depth-scale UNITS_PER_M (TUM logs: beats the log's depth_scale.txt;
// default 5000) and --intrinsics FX,FY,CX,CY (TUM logs and fakenect dumps: beats the log's
// intrinsics.txt or wayfinder_camera.txt; the image size is the log's own). When nothing declares a
// TUM log's depth unit and its first frame's median depth is below 0.3 m or beyond 8 m (implausible
// for a person-carried camera: a millimetre log read at 5000 units per metre reads 5x too near), a
// warning naming the log goes to stderr; the frames are delivered unchanged.
#pragma once

#include <array>
#include <memory>
#include <optional>
#include <string>

#include "sensors/rgbd_source.h"

namespace scenarios {

struct SourceSpecOptions {
  long max_frames = 0;   // 0 = the source's own end (sim and kinect: endless)
  double rate_hz = 30.0; // sim only
  // fakenect: dumps of a device give the IR camera's own depth (not registered to RGB; frames then
  // carry the Kinect depth intrinsics): what a statistics tool should look at.
  bool fakenect_native_depth = false;
  std::optional<double> depth_units_per_m;           // --depth-scale
  std::optional<std::array<double, 4>> intrinsics;   // --intrinsics: fx, fy, cx, cy (pixels)
};

// Plausible median depth of a person-carried camera's frame, metres.
inline constexpr double kMinPlausibleMedianDepthM = 0.3;
inline constexpr double kMaxPlausibleMedianDepthM = 8.0;

// "525,525,319.5,239.5" -> {fx, fy, cx, cy}. Throws wf::InputError naming --intrinsics when it is not
// four comma-separated finite numbers with fx, fy > 0.
std::array<double, 4> ParseIntrinsicsFlag(const std::string& text);
// Checks --depth-scale: throws wf::InputError unless in (0, 1e6].
double CheckDepthScaleFlag(double units_per_m);

// Throws wf::InputError for an unknown or malformed spec (listing the forms above).
std::unique_ptr<sensors::RgbdSource> OpenSource(const std::string& spec,
                                                const SourceSpecOptions& options = {});

}  // namespace scenarios
