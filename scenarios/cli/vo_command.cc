// `wayfinder vo`: visual odometry over a source, the camera-to-world trajectory in TUM format.
#include <CLI/CLI.hpp>

#include <cstdio>

#include <nlohmann/json.hpp>

#include "common/atomic_file.h"
#include "common/error.h"
#include "navstack/localization/visual_odometry.h"
#include "navstack/localization/vo_run.h"
#include "scenarios/cli/command.h"
#include "scenarios/cli/log_flags.h"
#include "scenarios/sensor_sources.h"
#include "sensors/trajectory.h"

namespace wfcli {
namespace {

class VoCommand : public Command {
 public:
  void Configure(CLI::App& app) override {
    app.add_option("--source", source_,
                   "tum:DIR | fakenect:DIR | sim:WORLD.xml:CAMERA | kinect[:N] | oni:FILE | a log folder")
        ->required();
    app.add_option("--method", method_, "wayfinder | opencv-rgbd | opencv-icp | opencv-rgbd-icp")
        ->capture_default_str();
    app.add_option("--out", out_, "estimated trajectory, TUM format (ok frames only)")->required();
    app.add_option("--stats", stats_, "per-run statistics and the lost frames, JSON");
    app.add_option("--frames", frames_, "at most this many frames (0 = until the source ends)")
        ->capture_default_str();
    log_flags_.Add(app);
    app.footer(
        "The trajectory starts at the first frame's ground-truth pose when the source has one, else at\n"
        "identity. Then: wayfinder eval traj --gt DIR/groundtruth.txt --est est.txt\n"
        "Example: wayfinder vo --source tum:../shared/data/tum_fr1_xyz --out est.txt --stats vo.json");
  }

  int Run() override {
    const navstack::VoMethod method = navstack::ParseVoMethod(method_);
    if (frames_ < 0) throw wf::InputError("--frames = " + std::to_string(frames_) + ": must be >= 0");
    const bool endless = source_.rfind("sim:", 0) == 0 || source_.rfind("kinect", 0) == 0;
    if (endless && frames_ == 0) {
      throw wf::InputError("--frames: required for the endless source " + source_);
    }
    scenarios::SourceSpecOptions so;
    so.max_frames = frames_;
    log_flags_.Apply(so);
    auto source = scenarios::OpenSource(source_, so);
    auto vo = navstack::CreateVisualOdometry(method);
    const navstack::VoRun run = navstack::RunVisualOdometry(*source, *vo);  // the source ends at --frames
    if (run.results.empty()) throw wf::InputError(source_ + ": no frames");
    sensors::WriteTumTrajectory(out_, run.estimate,
                                std::string("visual odometry (wayfinder vo --method ") +
                                    navstack::ToString(method) + ") of " + source->name());
    const navstack::VoSummary s = navstack::Summarize(run.results);
    std::printf("%s on %s: %ld frames, %ld ok, %ld lost, %ld stationary, %ld restarted tracking after a loss; "
                "%.2f ms per frame (%.0f fps)\n",
                navstack::ToString(method), source->name().c_str(), s.frames, s.ok, s.lost, s.stationary,
                s.restarted, s.mean_ms.total_ms,
                s.mean_ms.total_ms > 0 ? 1000.0 / s.mean_ms.total_ms : 0.0);
    if (!stats_.empty()) {
      nlohmann::json lost = nlohmann::json::array(), restarted = nlohmann::json::array();
      for (const navstack::VoResult& r : run.results) {
        if (r.status == navstack::VoStatus::kLost) {
          lost.push_back({{"t", sensors::FormatTumTimestamp(r.time)}, {"reason", r.reason}});
        } else if (r.restarted) {
          restarted.push_back({{"t", sensors::FormatTumTimestamp(r.time)}, {"reason", r.reason}});
        }
      }
      const nlohmann::json j = {
          {"method", navstack::ToString(method)},
          {"source", source->name()},
          {"frames", s.frames},
          {"ok", s.ok},
          {"lost", s.lost},
          {"restarted", s.restarted},
          {"stationary", s.stationary},
          {"mean_ms",
           {{"features", s.mean_ms.features_ms},
            {"index", s.mean_ms.index_ms},
            {"track", s.mean_ms.track_ms},
            {"icp", s.mean_ms.icp_ms},
            {"update", s.mean_ms.update_ms},
            {"total", s.mean_ms.total_ms}}},
          {"max_total_ms", s.max_total_ms},
          {"lost_frames", lost},
          {"restarted_frames", restarted}};
      wf::WriteFileAtomically(stats_, j.dump(2) + "\n");
    }
    return 0;
  }

 private:
  std::string source_, method_ = "wayfinder", out_, stats_;
  long frames_ = 0;
  LogFlags log_flags_;
};

}  // namespace

WAYFINDER_COMMAND("vo", "RGB-D visual odometry over a source: TUM trajectory, lost frames, timings",
                  VoCommand);

}  // namespace wfcli
