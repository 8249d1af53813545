// Parse time of the 1275x3141 CMU-Q plan, one core, with the per-stage split as counters (ms).
//
//   OMP_THREAD_LIMIT=1 build/bench/plan_bench
//
// Skips with a message when ../shared/data/floorplans_cmuq is absent. The tesseract engine is created
// once, outside the timed loop (as `plan eval` does).
#include <benchmark/benchmark.h>

#include <cstdio>
#include <filesystem>

#include <opencv2/imgcodecs.hpp>

#include "navstack/plan_parser.h"

namespace {

const std::filesystem::path kPlan =
    std::filesystem::path(WAYFINDER_SOURCE_DIR) / "../shared/data/floorplans_cmuq/CS-corridor-labelled.png";

void BM_ParseCsCorridor(benchmark::State& state) {
  const cv::Mat image = cv::imread(kPlan.string(), cv::IMREAD_UNCHANGED);
  if (image.empty()) {
    state.SkipWithError(("plan absent: " + kPlan.string()).c_str());
    return;
  }
  navstack::PlanParser parser;
  navstack::PlanParseTimings sum;
  int n = 0;
  for (auto _ : state) {
    const navstack::PlanParse p = parser.Parse(image);
    benchmark::DoNotOptimize(p.schema.nodes().data());
    sum.preprocess += p.timings.preprocess, sum.edges += p.timings.edges, sum.grouping += p.timings.grouping;
    sum.ocr += p.timings.ocr, sum.doors += p.timings.doors, sum.graph += p.timings.graph;
    state.counters["rooms"] = static_cast<double>(p.schema.rooms().size());
    state.counters["regions"] = p.candidate_regions;
    ++n;
  }
  if (n == 0) return;
  state.counters["preprocess_ms"] = sum.preprocess.count() / n;
  state.counters["edges_ms"] = sum.edges.count() / n;
  state.counters["grouping_ms"] = sum.grouping.count() / n;
  state.counters["ocr_ms"] = sum.ocr.count() / n;
  state.counters["doors_ms"] = sum.doors.count() / n;
  state.counters["graph_ms"] = sum.graph.count() / n;
}
BENCHMARK(BM_ParseCsCorridor)->Unit(benchmark::kMillisecond)->MinTime(3.0)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
