// `wayfinder sensors compare`: real and simulated depth side by side (missing pixels by range,
// quantisation steps, plane noise, missing bands beside edges).
#include <CLI/CLI.hpp>

#include <algorithm>
#include <cstdio>
#include <numeric>

#include <nlohmann/json.hpp>

#include "common/atomic_file.h"
#include "common/error.h"
#include "scenarios/cli/command.h"
#include "scenarios/cli/log_flags.h"
#include "scenarios/sensor_sources.h"
#include "sensors/depth_stats.h"

namespace wfcli {
namespace {

// `so` carries the --real log's depth scale and intrinsics (empty for --sim).
sensors::DepthStats Collect(const std::string& spec, long frames, std::string* name,
                            scenarios::SourceSpecOptions so = {}) {
  so.max_frames = frames;
  so.fakenect_native_depth = true;  // quantisation levels survive only in the IR camera's own depth
  auto source = scenarios::OpenSource(spec, so);
  *name = source->name();
  sensors::DepthStats s;
  for (long n = 0; n < frames; ++n) {
    auto f = source->Next();
    if (!f) break;
    s.Add(f->depth_m);
  }
  if (s.total_pixels == 0) throw wf::InputError(spec + ": no frames");
  return s;
}

double Mean(const std::vector<int>& v) {
  return v.empty() ? 0.0 : std::accumulate(v.begin(), v.end(), 0.0) / v.size();
}

class SensorsCompareCommand : public Command {
 public:
  void Configure(CLI::App& app) override {
    app.add_option("--real", real_, "real frames: a TUM log or fakenect dump folder (or a spec)")
        ->required();
    app.add_option("--sim", sim_, "simulated frames: a folder or source spec")->required();
    app.add_option("--frames", frames_, "frames to read from each")->capture_default_str();
    app.add_option("--out", out_, "also write the table as JSON");
    log_flags_.Add(app, "the --real TUM log");
  }

  int Run() override {
    std::string real_name, sim_name;
    scenarios::SourceSpecOptions so;
    log_flags_.Apply(so);
    const sensors::DepthStats r = Collect(real_, frames_, &real_name, so);
    const sensors::DepthStats s = Collect(sim_, frames_, &sim_name);
    nlohmann::json j = {{"real", real_name}, {"sim", sim_name}};
    std::printf("%-40s %14s %14s\n", "statistic", "real", "sim");
    auto row = [&](const std::string& name, double a, double b, const char* fmt) {
      char ra[32], rb[32];
      std::snprintf(ra, sizeof ra, fmt, a);
      std::snprintf(rb, sizeof rb, fmt, b);
      std::printf("%-40s %14s %14s\n", name.c_str(), ra, rb);
      j["rows"].push_back({{"statistic", name}, {"real", a}, {"sim", b}});
    };
    row("frames' pixels", r.total_pixels, s.total_pixels, "%.0f");
    row("missing, all (%)", 100.0 * r.total_missing / r.total_pixels,
        100.0 * s.total_missing / s.total_pixels, "%.2f");
    const char* bins[] = {"< 1 m", "1-2 m", "2-3 m", "3-4 m", ">= 4 m"};
    for (int b = 0; b < 5; ++b) {
      row(std::string("missing at range ") + bins[b] + " (%)",
          r.pixels[b] ? 100.0 * r.missing[b] / r.pixels[b] : 0.0,
          s.pixels[b] ? 100.0 * s.missing[b] / s.pixels[b] : 0.0, "%.2f");
    }
    row("missing, no valid neighbour (%)", 100.0 * r.missing_unknown / r.total_pixels,
        100.0 * s.missing_unknown / s.total_pixels, "%.2f");
    for (double z : {1.0, 2.0, 3.0}) {
      char name[64];
      std::snprintf(name, sizeof name, "depth step at %.0f m (mm)", z);
      row(name, 1000 * r.QuantisationStep(z), 1000 * s.QuantisationStep(z), "%.2f");
    }
    for (double z : {1.0, 2.0, 3.0}) {
      size_t nr = 0, ns = 0;
      const double a = r.PlaneNoise(z, &nr), b = s.PlaneNoise(z, &ns);
      char name[64];
      std::snprintf(name, sizeof name, "plane noise at %.0f m (mm, median)", z);
      row(name, 1000 * a, 1000 * b, "%.2f");
      std::snprintf(name, sizeof name, "  planar patches at %.0f m", z);
      row(name, nr, ns, "%.0f");
    }
    row("edge bands left of foreground (count)", r.band_left_of_foreground_px.size(),
        s.band_left_of_foreground_px.size(), "%.0f");
    row("  mean width (px)", Mean(r.band_left_of_foreground_px),
        Mean(s.band_left_of_foreground_px), "%.2f");
    row("edge bands right of foreground (count)", r.band_right_of_foreground_px.size(),
        s.band_right_of_foreground_px.size(), "%.0f");
    row("  mean width (px)", Mean(r.band_right_of_foreground_px),
        Mean(s.band_right_of_foreground_px), "%.2f");
    std::printf("real: %s\nsim:  %s\n", real_name.c_str(), sim_name.c_str());
    if (!out_.empty()) wf::WriteFileAtomically(out_, j.dump(2) + "\n");
    return 0;
  }

 private:
  std::string real_, sim_, out_;
  long frames_ = 30;
  LogFlags log_flags_;
};

}  // namespace

WAYFINDER_COMMAND("sensors compare",
                  "real vs simulated depth: missing pixels, steps, plane noise, edge bands",
                  SensorsCompareCommand);

}  // namespace wfcli
