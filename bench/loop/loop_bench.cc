// Real-time factor of the closed loop on the default scenario (scenarios/default.yaml) at 640x480 and
// 320x240, 30 Hz: simulated seconds per wall second of the loop, and the wall time per stage (render,
// localisation, perception, prediction, guidance, physics) per simulated second. Each iteration runs
// the first `sim_s` simulated seconds (the world comes from the cache after the first run).
// Run with OMP_THREAD_LIMIT=1 (tesseract) from the build folder: bench/loop_bench.
#include <benchmark/benchmark.h>

#include <filesystem>

#include "scenarios/runner.h"
#include "scenarios/scenario.h"

namespace {

void BM_DefaultScenarioLoop(benchmark::State& state) {
  const scenarios::Scenario sc =
      scenarios::LoadScenario(std::filesystem::path(WAYFINDER_SOURCE_DIR) / "scenarios" / "default.yaml");
  scenarios::RunOptions ro;
  ro.out_dir = std::filesystem::temp_directory_path() / "wayfinder_loop_bench";
  ro.voice = false;
  ro.report = false;
  ro.width = static_cast<int>(state.range(0));
  ro.height = static_cast<int>(state.range(1));
  ro.max_sim_s = 15.0;
  double sim = 0, loop = 0;
  scenarios::StageTimes st;
  for (auto _ : state) {
    const scenarios::Metrics m = scenarios::RunScenario(sc, ro);
    sim += m.sim_time_s;
    loop += m.sim_time_s / std::max(1e-9, m.real_time_factor);
    st.render_s += m.stages.render_s;
    st.perception_s += m.stages.perception_s;
    st.prediction_s += m.stages.prediction_s;
    st.guidance_s += m.stages.guidance_s;
    st.physics_s += m.stages.physics_s;
    st.localization_s += m.stages.localization_s;
  }
  state.counters["real_time_factor"] = sim / loop;
  state.counters["render_ms_per_sim_s"] = 1000 * st.render_s / sim;
  state.counters["perception_ms_per_sim_s"] = 1000 * st.perception_s / sim;
  state.counters["prediction_ms_per_sim_s"] = 1000 * st.prediction_s / sim;
  state.counters["guidance_ms_per_sim_s"] = 1000 * st.guidance_s / sim;
  state.counters["physics_ms_per_sim_s"] = 1000 * st.physics_s / sim;
  state.counters["localization_ms_per_sim_s"] = 1000 * st.localization_s / sim;
}
BENCHMARK(BM_DefaultScenarioLoop)->Args({640, 480})->Args({320, 240})->Iterations(1)->Unit(benchmark::kSecond);

}  // namespace

BENCHMARK_MAIN();
