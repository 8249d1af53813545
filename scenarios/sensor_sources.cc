#include "scenarios/sensor_sources.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>
#include <vector>

#include <opencv2/imgcodecs.hpp>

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

// Passes frames through; on the first, warns on stderr when its median depth is implausible.
class DepthPlausibilityWarning : public sensors::RgbdSource {
 public:
  explicit DepthPlausibilityWarning(std::unique_ptr<sensors::RgbdSource> inner)
      : inner_(std::move(inner)) {}
  std::string name() const override { return inner_->name(); }
  sensors::CameraIntrinsics intrinsics() const override { return inner_->intrinsics(); }

 private:
  std::optional<sensors::RgbdFrame> DoNext() override {
    std::optional<sensors::RgbdFrame> f = inner_->Next();
    if (f && !checked_) {
      checked_ = true;
      std::vector<float> z;
      z.reserve(f->depth_m.total());
      for (int v = 0; v < f->depth_m.rows; ++v) {
        const float* row = f->depth_m.ptr<float>(v);
        for (int u = 0; u < f->depth_m.cols; ++u) {
          if (row[u] > 0) z.push_back(row[u]);
        }
      }
      if (!z.empty()) {
        std::nth_element(z.begin(), z.begin() + z.size() / 2, z.end());
        const double median = z[z.size() / 2];
        if (median < kMinPlausibleMedianDepthM || median > kMaxPlausibleMedianDepthM) {
          std::fprintf(stderr,
                       "wayfinder: warning: %s: median depth of the first frame is %.3f m, "
                       "implausible for a person-carried camera (%.1f..%.1f m) at 5000 depth units "
                       "per metre; give --depth-scale UNITS_PER_M or a depth_scale.txt in the log\n",
                       inner_->name().c_str(), median, kMinPlausibleMedianDepthM,
                       kMaxPlausibleMedianDepthM);
        }
      }
    }
    return f;
  }
  std::unique_ptr<sensors::RgbdSource> inner_;
  bool checked_ = false;
};

// The flag's fx, fy, cx, cy at the size of the log's first RGB image.
sensors::CameraIntrinsics TumFlagIntrinsics(const std::filesystem::path& dir,
                                            const std::array<double, 4>& k) {
  const std::vector<sensors::TumListEntry> rgb = sensors::ReadTumList(dir / "rgb.txt");
  if (rgb.empty()) throw wf::InputError((dir / "rgb.txt").string() + ": no images listed");
  const std::filesystem::path first = dir / rgb.front().file;
  const cv::Mat image = cv::imread(first.string(), cv::IMREAD_UNCHANGED);
  if (image.empty()) throw wf::InputError(first.string() + ": not a readable image");
  sensors::CameraIntrinsics out;
  out.width = image.cols;
  out.height = image.rows;
  out.fx = k[0];
  out.fy = k[1];
  out.cx = k[2];
  out.cy = k[3];
  out.Validate("--intrinsics");
  return out;
}

constexpr const char* kForms =
    "expected sim:WORLD.xml:CAMERA, tum:DIR, fakenect:DIR, kinect[:N], openni2[:URI|FILE], oni:FILE, "
    "a log folder or a FILE.oni";

}  // namespace

std::array<double, 4> ParseIntrinsicsFlag(const std::string& text) {
  std::array<double, 4> k{};
  std::istringstream in(text);
  std::string item;
  int n = 0;
  bool ok = true;
  while (std::getline(in, item, ',')) {
    if (n >= 4) {
      ok = false;
      break;
    }
    try {
      size_t used = 0;
      k[n] = std::stod(item, &used);
      if (used != item.size() || !std::isfinite(k[n])) ok = false;
    } catch (const std::exception&) {
      ok = false;
    }
    ++n;
  }
  if (!ok || n != 4 || !(k[0] > 0 && k[1] > 0)) {
    throw wf::InputError("--intrinsics = \"" + text +
                         "\": expected FX,FY,CX,CY (pixels, four numbers, fx and fy > 0)");
  }
  return k;
}

double CheckDepthScaleFlag(double units_per_m) {
  sensors::CheckDepthUnitsPerM(units_per_m, "--depth-scale");
  return units_per_m;
}

std::unique_ptr<sensors::RgbdSource> OpenSource(const std::string& spec,
                                                const SourceSpecOptions& options) {
  const size_t colon = spec.find(':');
  const std::string kind = colon == std::string::npos ? spec : spec.substr(0, colon);
  const std::string rest = colon == std::string::npos ? "" : spec.substr(colon + 1);
  if (options.depth_units_per_m && kind != "tum" && colon != std::string::npos) {
    throw wf::InputError("--depth-scale: applies to TUM logs (tum:DIR), not to " + spec);
  }
  if (options.intrinsics && kind != "tum" && kind != "fakenect" && colon != std::string::npos) {
    throw wf::InputError("--intrinsics: applies to TUM logs and fakenect dumps, not to " + spec);
  }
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
    if (options.depth_units_per_m) o.depth_units_per_m = CheckDepthScaleFlag(*options.depth_units_per_m);
    if (options.intrinsics) o.intrinsics = TumFlagIntrinsics(rest, *options.intrinsics);
    auto source = std::make_unique<sensors::TumSource>(rest, o);
    if (source->depth_scale_declared()) return source;
    return std::make_unique<DepthPlausibilityWarning>(std::move(source));
  }
  if (kind == "fakenect") {
    sensors::FakenectDumpOptions o;
    o.max_frames = options.max_frames;
    if (options.fakenect_native_depth && !sensors::ReadFakenectCameraFile(rest)) {
      o.intrinsics = sensors::KinectDepthIntrinsics();
    }
    if (options.intrinsics) {
      sensors::CameraIntrinsics k = o.intrinsics ? *o.intrinsics : sensors::KinectDepthIntrinsics();
      k.fx = (*options.intrinsics)[0];
      k.fy = (*options.intrinsics)[1];
      k.cx = (*options.intrinsics)[2];
      k.cy = (*options.intrinsics)[3];
      k.Validate("--intrinsics");
      o.intrinsics = k;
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
