// `wayfinder sensors info`: what a source delivers (intrinsics, rate, frames, missing pixels).
#include <CLI/CLI.hpp>

#include <cstdio>

#include <opencv2/core.hpp>

#include "common/error.h"
#include "scenarios/cli/command.h"
#include "scenarios/cli/log_flags.h"
#include "scenarios/sensor_sources.h"

namespace wfcli {
namespace {

class SensorsInfoCommand : public Command {
 public:
  void Configure(CLI::App& app) override {
    app.add_option("source", source_, "sim:WORLD.xml:CAMERA | tum:DIR | fakenect:DIR | kinect[:N] | oni:FILE")
        ->required();
    app.add_option("--frames", frames_, "read at most this many frames")->capture_default_str();
    log_flags_.Add(app);
  }

  int Run() override {
    if (frames_ <= 0) throw wf::InputError("--frames = " + std::to_string(frames_) + ": must be > 0");
    scenarios::SourceSpecOptions so;
    so.max_frames = frames_;
    log_flags_.Apply(so);
    auto source = scenarios::OpenSource(source_, so);
    const sensors::CameraIntrinsics k = source->intrinsics();
    long n = 0, missing = 0, pixels = 0, posed = 0;
    sensors::Timestamp first{0}, last{0};
    double zmin = 1e9, zmax = 0;
    while (n < frames_) {
      auto f = source->Next();
      if (!f) break;
      if (n == 0) first = f->timestamp;
      last = f->timestamp;
      ++n;
      const cv::Mat valid = f->depth_m > 0.0f;
      const int v = cv::countNonZero(valid);
      missing += static_cast<long>(f->depth_m.total()) - v;
      pixels += static_cast<long>(f->depth_m.total());
      if (f->T_world_camera) ++posed;
      if (v > 0) {
        double lo, hi;
        cv::minMaxLoc(f->depth_m, &lo, &hi, nullptr, nullptr, valid);
        zmin = std::min(zmin, lo);
        zmax = std::max(zmax, hi);
      }
    }
    std::printf("source      %s\n", source->name().c_str());
    std::printf("intrinsics  %dx%d fx %.3f fy %.3f cx %.3f cy %.3f\n", k.width, k.height, k.fx, k.fy,
                k.cx, k.cy);
    std::printf("frames      %ld read (limit %ld), %ld with a pose\n", n, frames_, posed);
    const double span_s = (last - first).count() * 1e-9;
    if (n > 1 && span_s > 0) std::printf("rate        %.2f Hz over %.3f s\n", (n - 1) / span_s, span_s);
    if (pixels > 0) {
      std::printf("missing     %.2f %% of depth pixels\n", 100.0 * missing / pixels);
      if (zmax > 0) std::printf("depth       %.3f .. %.3f m\n", zmin, zmax);
    }
    return 0;
  }

 private:
  std::string source_;
  long frames_ = 1000;
  LogFlags log_flags_;
};

}  // namespace

WAYFINDER_COMMAND("sensors info", "intrinsics, rate, frame count and missing-pixel ratio of a source",
                  SensorsInfoCommand);

}  // namespace wfcli
