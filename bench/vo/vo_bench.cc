// Visual odometry side by side: per log and method ATE RMSE, RPE over 1 s, ms per frame (ours split by
// stage), frames lost; then a long run of ours (the log's frames played back and forth at 30 Hz) with
// ms per frame near its start and end and the process's RSS. A table printer, not a pass/fail test.
//   vo_bench [LOG_DIR ...] [--long N]     (default: ../shared/data/tum_fr1_xyz, N = 3000)
// For the one-core figure: taskset -c 0 build/bench/vo_bench
#include <cstdio>
#include <cstring>
#include <fstream>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "navstack/localization/feature_vo.h"
#include "navstack/localization/vo_run.h"
#include "scenarios/trajectory_eval.h"
#include "sensors/tum_log.h"

namespace {

long RssKb() {
  std::ifstream in("/proc/self/status");
  std::string key;
  long kb = 0;
  while (in >> key) {
    if (key == "VmRSS:") {
      in >> kb;
      return kb;
    }
    in.ignore(1 << 12, '\n');
  }
  return kb;
}

// Replays `frames` forward then backward, restamped at 30 Hz, for `n` frames.
class PingPong : public sensors::RgbdSource {
 public:
  PingPong(std::vector<sensors::RgbdFrame> frames, long n) : frames_(std::move(frames)), n_(n) {}
  std::string name() const override { return "ping-pong"; }
  sensors::CameraIntrinsics intrinsics() const override { return frames_[0].intrinsics; }

 private:
  std::optional<sensors::RgbdFrame> DoNext() override {
    if (i_ >= n_) return std::nullopt;
    const long period = 2 * static_cast<long>(frames_.size()) - 2;
    const long k = i_ % period;
    const long j = k < static_cast<long>(frames_.size()) ? k : period - k;
    sensors::RgbdFrame f = frames_[j];
    f.timestamp = std::chrono::nanoseconds(1'000'000'000LL + i_ * 33'333'333LL);
    f.T_world_camera.reset();
    ++i_;
    return f;
  }
  std::vector<sensors::RgbdFrame> frames_;
  long n_, i_ = 0;
};

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> logs;
  long long_frames = 3000;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--long") && i + 1 < argc) {
      long_frames = std::atol(argv[++i]);
    } else {
      logs.push_back(argv[i]);
    }
  }
  if (logs.empty()) logs.push_back(WAYFINDER_SOURCE_DIR "/../shared/data/tum_fr1_xyz");
  cv::setNumThreads(1);  // one core, for every method
  const long rss_start = RssKb();
  std::printf("%-28s %-16s %6s %5s %9s %9s %8s  %s\n", "log", "method", "frames", "lost", "ATE(m)",
              "RPE1s(m)", "ms/frame", "stages (features/index/icp/update ms)");
  for (const std::string& log : logs) {
    for (navstack::VoMethod m : {navstack::VoMethod::kWayfinder, navstack::VoMethod::kOpenCvRgbd,
                                 navstack::VoMethod::kOpenCvIcp, navstack::VoMethod::kOpenCvRgbdIcp}) {
      sensors::TumSource source(log);
      auto vo = navstack::CreateVisualOdometry(m);
      const navstack::VoRun run = navstack::RunVisualOdometry(source, *vo);
      const navstack::VoSummary s = navstack::Summarize(run.results);
      double ate = -1, rpe = -1;
      try {
        const auto e = scenarios::EvaluateTrajectory(source.groundtruth(), run.estimate);
        ate = e.ate_m.rmse;
        rpe = e.rpe_trans_m.count ? e.rpe_trans_m.rmse : -1;
      } catch (const std::exception& e) {
        std::fprintf(stderr, "%s: %s\n", log.c_str(), e.what());
      }
      std::printf("%-28s %-16s %6ld %5ld %9.4f %9.4f %8.2f", log.substr(log.rfind('/') + 1).c_str(),
                  navstack::ToString(m), s.frames, s.lost, ate, rpe, s.mean_ms.total_ms);
      if (m == navstack::VoMethod::kWayfinder) {
        std::printf("  %.2f / %.2f / %.2f / %.2f", s.mean_ms.features_ms, s.mean_ms.index_ms,
                    s.mean_ms.icp_ms, s.mean_ms.update_ms);
      }
      std::printf("\n");
    }
  }
  // The long run: flat cost and memory with the model at its bound.
  std::vector<sensors::RgbdFrame> frames;
  {
    sensors::TumSource source(logs.front());
    while (auto f = source.Next()) frames.push_back(std::move(*f));
  }
  PingPong source(std::move(frames), long_frames);
  navstack::FeatureVo vo;
  const long rss_before = RssKb();
  const navstack::VoRun run = navstack::RunVisualOdometry(source, vo);
  auto window_ms = [&](long from) {
    double sum = 0;
    long n = 0;
    for (long i = from; i < from + 100 && i < static_cast<long>(run.results.size()); ++i, ++n) {
      sum += run.results[i].ms.total_ms;
    }
    return n ? sum / n : 0.0;
  };
  const long last = static_cast<long>(run.results.size()) - 100;
  const navstack::VoSummary s = navstack::Summarize(run.results);
  std::printf("\nlong run (ours, %ld frames of %s back and forth at 30 Hz): %ld lost, model %d features\n",
              s.frames, logs.front().c_str(), s.lost, run.results.back().model_size);
  std::printf("  ms per frame: frames 100-199 %.2f, frames %ld-%ld %.2f, mean %.2f (%.0f fps)\n",
              window_ms(100), last, last + 99, window_ms(last), s.mean_ms.total_ms,
              1000.0 / s.mean_ms.total_ms);
  std::printf("  RSS: program start %ld kB, before the long run %ld kB, after %ld kB\n", rss_start,
              rss_before, RssKb());
  return 0;
}
