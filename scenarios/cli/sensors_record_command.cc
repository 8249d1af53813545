// `wayfinder sensors record`: copy any RGB-D source into a TUM log, a fakenect dump or an .oni file.
#include <CLI/CLI.hpp>

#include <cstdio>
#include <random>

#include "common/error.h"
#include "scenarios/cli/command.h"
#include "scenarios/cli/log_flags.h"
#include "scenarios/sensor_sources.h"
#include "sensors/fakenect.h"
#include "sensors/kinect_model.h"
#include "sensors/oni_writer.h"
#include "sensors/tum_log.h"

namespace wfcli {
namespace {

class SensorsRecordCommand : public Command {
 public:
  void Configure(CLI::App& app) override {
    app.add_option("--source", source_,
                   "sim:WORLD.xml:CAMERA | tum:DIR | fakenect:DIR | kinect[:N] | oni:FILE")
        ->required();
    app.add_option("--out", out_, "output folder (oni: output file)")->required();
    app.add_option("--format", format_,
                   "tum, fakenect, or oni (an OpenNI recording any OpenNI2 application plays)")
        ->check(CLI::IsMember({"tum", "fakenect", "oni"}))
        ->capture_default_str();
    app.add_option("--frames", frames_, "number of frames (0 = until the source ends)")
        ->capture_default_str();
    app.add_flag("--kinect-model", kinect_model_, "pass frames through the Kinect v1 model");
    app.add_option("--seed", seed_, "seed of the Kinect model")->capture_default_str();
    log_flags_.Add(app);
    app.footer(
        "Example: wayfinder sensors record --source sim:worlds/demo/demo.xml:corridor "
        "--kinect-model --frames 30 --out out/sim_tum");
  }

  int Run() override {
    if (frames_ < 0) throw wf::InputError("--frames = " + std::to_string(frames_) + ": must be >= 0");
    const bool endless = source_.rfind("sim:", 0) == 0 || source_.rfind("kinect", 0) == 0;
    if (endless && frames_ == 0) {
      throw wf::InputError("--frames: required for the endless source " + source_);
    }
    scenarios::SourceSpecOptions so;
    so.max_frames = frames_;
    log_flags_.Apply(so);
    std::unique_ptr<sensors::RgbdSource> source = scenarios::OpenSource(source_, so);
    if (kinect_model_) {
      source = std::make_unique<sensors::KinectModelSource>(
          std::move(source), sensors::KinectModelOptions{}, std::mt19937(seed_));
    }
    const long n = format_ == "tum"        ? sensors::RecordTum(*source, out_, frames_)
                   : format_ == "fakenect" ? sensors::RecordFakenect(*source, out_, frames_)
                                           : sensors::RecordOni(*source, out_, frames_);
    std::printf("recorded %ld frames of %s as %s into %s\n", n, source->name().c_str(),
                format_.c_str(), out_.c_str());
    return 0;
  }

 private:
  std::string source_, out_, format_ = "tum";
  long frames_ = 0;
  bool kinect_model_ = false;
  unsigned seed_ = 1;
  LogFlags log_flags_;
};

}  // namespace

WAYFINDER_COMMAND_GROUP("sensors", "RGB-D sources: record, inspect, compare with real Kinect data");
WAYFINDER_COMMAND("sensors record", "copy an RGB-D source into a TUM log, a fakenect dump or an .oni file",
                  SensorsRecordCommand);

}  // namespace wfcli
