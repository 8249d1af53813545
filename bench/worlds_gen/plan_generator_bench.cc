// Floor-plan generation time for a 40-room floor, clean and snapshot, per layout; and PNG encoding of
// the result (what `world generate` also pays). One thread.
//
//   build/bench/plan_generator_bench --benchmark_out=plan_gen.json --benchmark_out_format=json
#include <benchmark/benchmark.h>

#include <opencv2/imgcodecs.hpp>

#include "worlds/plan_generator.h"

namespace {

const char* kLayouts[] = {"double", "L", "T", "loop"};

void BM_GeneratePlan(benchmark::State& state) {
  worlds::PlanGeneratorOptions o;
  o.rooms = 40;
  o.layout = kLayouts[state.range(0)];
  o.snapshot = state.range(1) != 0;
  o.wall_style = state.range(2) != 0 ? "double" : "solid";
  unsigned seed = 1;
  size_t pixels = 0;
  for (auto _ : state) {
    o.seed = seed++ % 8 + 1;  // a few different plans, same set every run
    worlds::GeneratedPlan p = worlds::GeneratePlan(o);
    pixels = p.image.total();
    benchmark::DoNotOptimize(p.image.data);
  }
  state.counters["megapixels"] = pixels / 1e6;
  state.SetLabel(o.layout + (o.snapshot ? " snapshot" : " clean") + " " + o.wall_style);
}

void BM_EncodePng(benchmark::State& state) {
  worlds::PlanGeneratorOptions o;
  o.rooms = 40;
  const worlds::GeneratedPlan p = worlds::GeneratePlan(o);
  std::vector<uchar> bytes;
  for (auto _ : state) {
    cv::imencode(".png", p.image, bytes);
    benchmark::DoNotOptimize(bytes.data());
  }
  state.counters["bytes"] = static_cast<double>(bytes.size());
}

BENCHMARK(BM_GeneratePlan)
    ->ArgsProduct({{0, 1, 2, 3}, {0, 1}, {0, 1}})
    ->ArgNames({"layout", "snapshot", "double_walls"})
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_EncodePng)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
