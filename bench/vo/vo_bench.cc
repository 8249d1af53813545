// Visual odometry side by side: per log and method ATE RMSE, RPE over 1 s, ms per frame (ours split by
// stage), frames lost; then a long run of ours (the log's frames played back and forth at 30 Hz) with
// ms per frame near its start and end and the process's RSS. A table printer, not a pass/fail test.
//   vo_bench [LOG_DIR ...] [--long N] [--json FILE] [--long-out FILE]
// (default: ../shared/data/tum_fr1_xyz, N = 3000; N = 0 skips the long run; --json's FILE gets the
// same figures as JSON, --long-out's the long run's poses in TUM format, to compare two builds).
// For the one-core figure: taskset -c 0 build/bench/vo_bench
#include <cstdio>
#include <cstring>
#include <fstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include "navstack/localization/feature_vo.h"
#include "navstack/localization/vo_run.h"
#include "scenarios/trajectory_eval.h"
#include "sensors/trajectory.h"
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
    const sensors::Timestamp t(1'000'000'000LL + i_ * 33'333'333LL);
    if (f.depth_timestamp) {
      // Played backwards, a depth image taken before its RGB image is one taken after it.
      const sensors::Timestamp offset = *f.depth_timestamp - f.timestamp;
      f.depth_timestamp = k < static_cast<long>(frames_.size()) ? t + offset : t - offset;
    }
    f.timestamp = t;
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
  std::string json_path, long_out;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--long") && i + 1 < argc) {
      char* end = nullptr;
      long_frames = std::strtol(argv[++i], &end, 10);
      // The long run compares its first and last hundred frames after the first hundred.
      if (*end != '\0' || (long_frames != 0 && long_frames < 300)) {
        std::fprintf(stderr, "vo_bench: --long %s: expected 0 (no long run) or a frame count >= 300\n",
                     argv[i]);
        return 2;
      }
    } else if (!std::strcmp(argv[i], "--json") && i + 1 < argc) {
      json_path = argv[++i];
    } else if (!std::strcmp(argv[i], "--long-out") && i + 1 < argc) {
      long_out = argv[++i];
    } else if (argv[i][0] == '-') {
      std::fprintf(stderr, "vo_bench: unknown option %s (usage: vo_bench [LOG_DIR ...] [--long N] [--json FILE] [--long-out FILE])\n",
                   argv[i]);
      return 2;
    } else {
      logs.push_back(argv[i]);
    }
  }
  nlohmann::ordered_json json = {{"methods", nlohmann::ordered_json::array()}};
  if (logs.empty()) logs.push_back(WAYFINDER_SOURCE_DIR "/../shared/data/tum_fr1_xyz");
  cv::setNumThreads(1);  // one core, for every method
  const long rss_start = RssKb();
  std::printf("%-28s %-16s %6s %5s %9s %9s %8s  %s\n", "log", "method", "frames", "lost", "ATE(m)",
              "RPE1s(m)", "ms/frame", "stages (features/index/track/icp/update ms)");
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
      json["methods"].push_back({{"log", log},
                                 {"method", navstack::ToString(m)},
                                 {"frames", s.frames},
                                 {"lost", s.lost},
                                 {"ate_rmse_m", ate},
                                 {"rpe_1s_m", rpe},
                                 {"ms_per_frame", s.mean_ms.total_ms},
                                 {"stages_ms",
                                  {{"features", s.mean_ms.features_ms},
                                   {"index", s.mean_ms.index_ms},
                                   {"track", s.mean_ms.track_ms},
                                   {"icp", s.mean_ms.icp_ms},
                                   {"update", s.mean_ms.update_ms}}}});
      if (m == navstack::VoMethod::kWayfinder) {
        std::printf("  %.2f / %.2f / %.2f / %.2f / %.2f", s.mean_ms.features_ms, s.mean_ms.index_ms,
                    s.mean_ms.track_ms, s.mean_ms.icp_ms, s.mean_ms.update_ms);
      }
      std::printf("\n");
    }
  }
  // The long run: flat cost and memory with the model at its bound.
  if (long_frames > 0) {
  std::vector<sensors::RgbdFrame> frames;
  {
    sensors::TumSource source(logs.front());
    while (auto f = source.Next()) frames.push_back(std::move(*f));
  }
  PingPong source(std::move(frames), long_frames);
  navstack::FeatureVo vo;
  const long rss_before = RssKb();
  const navstack::VoRun run = navstack::RunVisualOdometry(source, vo);
  if (!long_out.empty()) sensors::WriteTumTrajectory(long_out, run.estimate, "vo_bench long run");
  // Mean stage times over the hundred frames from `from`.
  auto window = [&](long from) {
    navstack::VoStageTimes sum;
    long n = 0;
    for (long i = from; i < from + 100 && i < static_cast<long>(run.results.size()); ++i, ++n) {
      const navstack::VoStageTimes& t = run.results[i].ms;
      sum.features_ms += t.features_ms;
      sum.index_ms += t.index_ms;
      sum.track_ms += t.track_ms;
      sum.icp_ms += t.icp_ms;
      sum.update_ms += t.update_ms;
      sum.total_ms += t.total_ms;
    }
    if (n == 0) return sum;
    for (double* v : {&sum.features_ms, &sum.index_ms, &sum.track_ms, &sum.icp_ms, &sum.update_ms,
                      &sum.total_ms}) {
      *v /= n;
    }
    return sum;
  };
  auto window_ms = [&](long from) { return window(from).total_ms; };
  auto print_stages = [&](const char* what, long from) {
    const navstack::VoStageTimes t = window(from);
    std::printf("  %-14s %.2f / %.2f / %.2f / %.2f / %.2f ms (features/index/track/icp/update)\n", what,
                t.features_ms, t.index_ms, t.track_ms, t.icp_ms, t.update_ms);
  };
  const long last = static_cast<long>(run.results.size()) - 100;
  const navstack::VoSummary s = navstack::Summarize(run.results);
  std::printf("\nlong run (ours, %ld frames of %s back and forth at 30 Hz): %ld lost, model %d features, "
              "%ld kd-tree builds\n",
              s.frames, logs.front().c_str(), s.lost, run.results.back().model_size, vo.index_rebuilds());
  std::printf("  ms per frame: frames 100-199 %.2f, frames %ld-%ld %.2f, mean %.2f (%.0f fps)\n",
              window_ms(100), last, last + 99, window_ms(last), s.mean_ms.total_ms,
              1000.0 / s.mean_ms.total_ms);
  print_stages("frames 100-199", 100);
  print_stages("last 100", last);
  const long rss_after = RssKb();
  std::printf("  RSS: program start %ld kB, before the long run %ld kB, after %ld kB\n", rss_start,
              rss_before, rss_after);
  json["long_run"] = {{"frames", s.frames},
                      {"lost", s.lost},
                      {"model_features", run.results.back().model_size},
                      {"kd_tree_builds", vo.index_rebuilds()},
                      {"ms_frames_100_199", window_ms(100)},
                      {"ms_last_100", window_ms(last)},
                      {"ms_mean", s.mean_ms.total_ms},
                      {"rss_kb_start", rss_start},
                      {"rss_kb_before", rss_before},
                      {"rss_kb_after", rss_after}};
  }
  if (!json_path.empty()) {
    std::ofstream out(json_path);
    out << json.dump(2) << "\n";
    if (!out) {
      std::fprintf(stderr, "vo_bench: %s: cannot write\n", json_path.c_str());
      return 1;
    }
  }
  return 0;
}
