// Parse time of the 1275x3141 CMU-Q plan, one core, with the per-stage split as counters (wall ms;
// on a loaded machine compare the CPU column), and the OCR engine alone on rendered labels.
//
//   build/bench/plan_bench
//
// TextReader keeps tesseract's OpenMP on the calling thread itself; OMP_THREAD_LIMIT=1 is no longer
// needed (and changes nothing). Skips with a message when ../shared/data/floorplans_cmuq is absent.
// The tesseract engine is created once, outside the timed loop (as `plan eval` does).
#include <benchmark/benchmark.h>

#include <cstdio>
#include <filesystem>
#include <vector>

#include <opencv2/freetype.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "bench/heap_policy.h"
#include "navstack/ocr.h"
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
  state.counters["heap_kept"] = BenchHeapKept() ? 1 : 0;
  state.counters["preprocess_ms"] = sum.preprocess.count() / n;
  state.counters["edges_ms"] = sum.edges.count() / n;
  state.counters["grouping_ms"] = sum.grouping.count() / n;
  state.counters["ocr_ms"] = sum.ocr.count() / n;
  state.counters["doors_ms"] = sum.doors.count() / n;
  state.counters["graph_ms"] = sum.graph.count() / n;
}
BENCHMARK(BM_ParseCsCorridor)->Unit(benchmark::kMillisecond)->MinTime(3.0)->UseRealTime();

// One ReadLine per label: DejaVu Sans, cap height 40 px, white margin, as the parser's crops are.
void BM_ReadLabel(benchmark::State& state) {
  const char* const kFont = "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf";
  if (!std::filesystem::exists(kFont)) {
    state.SkipWithError("fonts-dejavu-core absent");
    return;
  }
  auto ft = cv::freetype::createFreeType2();
  ft->loadFontData(kFont, 0);
  std::vector<cv::Mat> crops;
  for (const char* label : {"1013", "2154", "B204", "6017A", "EXIT", "ELEVATOR", "STAIRS", "WOMEN"}) {
    int baseline = 0;
    const cv::Size size = ft->getTextSize(label, 40, -1, &baseline);
    cv::Mat bgr(size.height + 60, size.width + 60, CV_8UC3, cv::Scalar::all(255)), gray;
    ft->putText(bgr, label, {30, 30 + size.height}, 40, cv::Scalar::all(0), -1, cv::LINE_AA, true);
    cv::cvtColor(bgr, gray, cv::COLOR_BGR2GRAY);
    crops.push_back(gray);
  }
  navstack::TextReader reader;
  size_t i = 0;
  for (auto _ : state) {
    const navstack::OcrResult r = reader.ReadLine(crops[i++ % crops.size()]);
    benchmark::DoNotOptimize(r.text.data());
  }
}
BENCHMARK(BM_ReadLabel)->Unit(benchmark::kMillisecond)->MinTime(2.0);

}  // namespace

BENCHMARK_MAIN();
