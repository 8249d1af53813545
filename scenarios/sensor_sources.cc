#include "scenarios/sensor_sources.h"

#include <filesystem>

#include "common/error.h"
#include "sensors/fakenect.h"
#include "sensors/freenect_source.h"
#include "sensors/openni2_source.h"
#include "sensors/tum_log.h"
#include "sim/mujoco_model.h"
#include "sim/rendered_rgbd_source.h"

namespace scenarios {
namespace {

// The rendered source borrows its model; this one owns it.
class OwningSimSource : public sensors::RgbdSource {
 public:
  OwningSimSource(sim::MjModelPtr model, const std::string& camera,
                  const sim::RenderedSourceOptions& options)
      : model_(std::move(model)), inner_(*model_, camera, options) {}
  std::string name() const override { return inner_.name(); }
  sensors::CameraIntrinsics intrinsics() const override { return inner_.intrinsics(); }

 private:
  std::optional<sensors::RgbdFrame> DoNext() override { return inner_.Next(); }
  sim::MjModelPtr model_;
  sim::RenderedRgbdSource inner_;
};

constexpr const char* kForms =
    "expected sim:WORLD.xml:CAMERA, tum:DIR, fakenect:DIR, kinect[:N], openni2[:URI|FILE], oni:FILE, "
    "a log folder or a FILE.oni";

}  // namespace

std::unique_ptr<sensors::RgbdSource> OpenSource(const std::string& spec,
                                                const SourceSpecOptions& options) {
  const size_t colon = spec.find(':');
  const std::string kind = colon == std::string::npos ? spec : spec.substr(0, colon);
  const std::string rest = colon == std::string::npos ? "" : spec.substr(colon + 1);
  if (kind == "sim") {
    const size_t last = rest.rfind(':');
    if (last == std::string::npos || last == 0 || last + 1 == rest.size()) {
      throw wf::InputError("--source \"" + spec + "\": expected sim:WORLD.xml:CAMERA");
    }
    sim::RenderedSourceOptions o;
    o.max_frames = options.max_frames;
    o.rate_hz = options.rate_hz;
    return std::make_unique<OwningSimSource>(sim::LoadModelFromFile(rest.substr(0, last)),
                                             rest.substr(last + 1), o);
  }
  if (kind == "tum") {
    sensors::TumLogOptions o;
    o.max_frames = options.max_frames;
    return std::make_unique<sensors::TumSource>(rest, o);
  }
  if (kind == "fakenect") {
    sensors::FakenectDumpOptions o;
    o.max_frames = options.max_frames;
    if (options.fakenect_native_depth && !sensors::ReadFakenectCameraFile(rest)) {
      o.intrinsics = sensors::KinectDepthIntrinsics();
    }
    return std::make_unique<sensors::FakenectDumpSource>(rest, o);
  }
  if (kind == "kinect") {
    sensors::FreenectSourceOptions o;
    o.max_frames = options.max_frames;
    if (!rest.empty()) {
      try {
        o.device_index = std::stoi(rest);
      } catch (const std::exception&) {
        throw wf::InputError("--source \"" + spec + "\": kinect:N needs a device number");
      }
    }
    // A dump this project wrote declares its (already registered) camera.
    if (const char* path = std::getenv("FAKENECT_PATH")) {
      o.intrinsics = sensors::ReadFakenectCameraFile(path);
      o.event_error_ends_stream = true;
    }
    return std::make_unique<sensors::FreenectSource>(o);
  }
  if (kind == "openni2" || kind == "oni") {
    if (kind == "oni" && !std::filesystem::is_regular_file(rest)) {
      throw wf::InputError("--source \"" + spec + "\": " + (rest.empty() ? "expected oni:FILE" : rest + ": no such recording"));
    }
    sensors::OpenNi2SourceOptions o;
    o.uri = rest;
    o.max_frames = options.max_frames;
    return std::make_unique<sensors::OpenNi2Source>(o);
  }
  if (spec.size() > 4 && spec.substr(spec.size() - 4) == ".oni" && std::filesystem::is_regular_file(spec)) {
    return OpenSource("oni:" + spec, options);
  }
  if (colon == std::string::npos && std::filesystem::is_directory(spec)) {
    if (std::filesystem::exists(std::filesystem::path(spec) / "rgb.txt")) {
      return OpenSource("tum:" + spec, options);
    }
    if (std::filesystem::exists(std::filesystem::path(spec) / "INDEX.txt")) {
      return OpenSource("fakenect:" + spec, options);
    }
  }
  throw wf::InputError("--source \"" + spec + "\": " + kForms);
}

}  // namespace scenarios
