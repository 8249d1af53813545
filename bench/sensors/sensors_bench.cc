// Sensor-side costs: the Kinect v1 model per 640x480 frame (target < 3 ms on one core), TUM log read
// throughput, fakenect dump read throughput (direct reader; libfreenect's fakenect itself sleeps to
// replay at the recorded rate, so it runs at the recording's ~30 Hz by design).
//
//   build/bench/sensors_bench --benchmark_out=sensors.json --benchmark_out_format=json
//
// The TUM and fakenect cases read ../shared/data and skip when it is absent.
#include <benchmark/benchmark.h>

#include <filesystem>
#include <random>

#include "sensors/fakenect.h"
#include "sensors/kinect_model.h"
#include "sensors/tum_log.h"

namespace {

const std::filesystem::path kData = std::filesystem::path(WAYFINDER_SOURCE_DIR) / "../shared/data";

// A corridor-like frame: floor, walls and a box, so that edges, shadows and normals all do work.
sensors::RgbdFrame Scene() {
  sensors::RgbdFrame f;
  f.intrinsics = sensors::CameraIntrinsics::FromVerticalFov(640, 480, 0.8);
  f.rgb = cv::Mat(480, 640, CV_8UC3, cv::Scalar(120, 110, 100));
  f.depth_m = cv::Mat(480, 640, CV_32FC1);
  for (int v = 0; v < 480; ++v) {
    for (int u = 0; u < 640; ++u) {
      const double dv = v - 239.5, du = std::abs(u - 319.5);
      double z = 3.8;
      if (dv > 1) z = std::min(z, 1.0 * f.intrinsics.fy / dv);   // floor 1 m below
      if (du > 1) z = std::min(z, 1.2 * f.intrinsics.fx / du);   // walls 1.2 m aside
      f.depth_m.at<float>(v, u) = static_cast<float>(z);
    }
  }
  f.depth_m(cv::Rect(380, 200, 80, 120)).setTo(cv::Scalar(1.5f));
  return f;
}

// Applies the model to a fresh copy of `clean` per iteration, in buffers the frame owns, as a source
// hands them out (the copy, ~0.1 ms, is counted); the model then swaps buffers instead of allocating.
void ApplyModelLoop(benchmark::State& state, const sensors::KinectModelOptions& o, const sensors::RgbdFrame& clean) {
  sensors::KinectModel model(o);
  std::mt19937 rng(1);
  sensors::RgbdFrame f = clean;
  for (auto _ : state) {
    clean.depth_m.copyTo(f.depth_m);
    clean.rgb.copyTo(f.rgb);
    model.Apply(f, rng);
    benchmark::DoNotOptimize(f.depth_m.data);
    benchmark::DoNotOptimize(f.rgb.data);
  }
}

void BM_KinectModel(benchmark::State& state) {
  sensors::KinectModelOptions o;
  o.motion_blur_px = static_cast<int>(state.range(0));
  ApplyModelLoop(state, o, Scene());
  state.counters["fps"] = benchmark::Counter(static_cast<double>(state.iterations()),
                                             benchmark::Counter::kIsRate);
}
BENCHMARK(BM_KinectModel)->Arg(0)->Arg(9)->ArgName("blur_px")->Unit(benchmark::kMillisecond)
    ->MinTime(2.0)->UseRealTime();

// The split of BM_KinectModel: depth alone (arg 0) and RGB alone (arg 1), same scene and copies.
void BM_KinectModelPart(benchmark::State& state) {
  sensors::RgbdFrame clean = Scene();
  if (state.range(0) == 0) {
    clean.rgb = cv::Mat();
  } else {
    clean.depth_m = cv::Mat();
  }
  ApplyModelLoop(state, sensors::KinectModelOptions{}, clean);
}
BENCHMARK(BM_KinectModelPart)->Arg(0)->Arg(1)->ArgName("rgb")->Unit(benchmark::kMillisecond)
    ->MinTime(2.0);

template <class Source, class... Args>
void ReadAll(benchmark::State& state, const std::filesystem::path& dir, Args... args) {
  if (!std::filesystem::exists(dir)) {
    state.SkipWithError(("absent: " + dir.string()).c_str());
    return;
  }
  long frames = 0;
  for (auto _ : state) {
    Source s(dir, args...);
    while (auto f = s.Next()) {
      benchmark::DoNotOptimize(f->depth_m.data);
      ++frames;
    }
  }
  state.counters["frames/s"] =
      benchmark::Counter(static_cast<double>(frames), benchmark::Counter::kIsRate);
}

void BM_TumRead(benchmark::State& state) {
  ReadAll<sensors::TumSource>(state, kData / "tum_fr1_xyz", sensors::TumLogOptions{});
}
BENCHMARK(BM_TumRead)->Unit(benchmark::kMillisecond)->MinTime(3.0)->UseRealTime();

void BM_FakenectRead(benchmark::State& state) {
  sensors::FakenectDumpOptions o;
  if (state.range(0) == 0) o.intrinsics = sensors::KinectDepthIntrinsics();  // no registration
  ReadAll<sensors::FakenectDumpSource>(state, kData / "kinect1_fakenect/session", o);
}
BENCHMARK(BM_FakenectRead)->Arg(0)->Arg(1)->ArgName("register")->Unit(benchmark::kMillisecond)
    ->MinTime(3.0)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
