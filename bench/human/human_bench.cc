// The human side of the simulator: Fajen-Warren steps, path predictions, avatar physics steps.
//
//   build/bench/human_bench --benchmark_out=human.json --benchmark_out_format=json
//
// Worlds for the avatar: the shipped demo (worlds/demo/demo.xml, ~15 geoms) and an inline
// 40-room building (an 80 m corridor with 20 rooms of 4 m x 3 m on each side, each behind a 1 m door,
// ~200 wall geoms).
#include <benchmark/benchmark.h>

#include <numbers>
#include <sstream>

#include "belt_model/cue_perception.h"
#include "navstack/fajen_warren.h"
#include "sim/avatar.h"

namespace {

std::vector<navstack::Obstacle> FiveObstacles() {
  return {{{2.0, 0.6}, 0.2}, {{4.0, -0.5}, 0.3}, {{5.5, 0.4}, 0.2}, {{7.0, -0.3}, 0.25},
          {{8.5, 0.5}, 0.2}};
}

void BM_FajenWarrenStep(benchmark::State& state) {
  navstack::FajenWarrenModel model;
  const std::vector<navstack::Obstacle> all = FiveObstacles();
  const std::span<const navstack::Obstacle> obstacles(all.data(), state.range(0));
  navstack::WalkerState s;
  s.heading_rad = 0.3;
  const Eigen::Vector2d goal(1e6, 0.0);  // far away: the walker never arrives
  for (auto _ : state) {
    model.Step(s, goal, obstacles);
    benchmark::DoNotOptimize(s);
  }
  state.counters["steps_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_FajenWarrenStep)->Arg(0)->Arg(5)->ArgName("obstacles");

void BM_PredictPath10m(benchmark::State& state) {
  navstack::FajenWarrenModel model;
  const std::vector<navstack::Obstacle> obstacles = FiveObstacles();
  navstack::WalkerState start;
  start.heading_rad = 0.2;
  long points = 0;
  for (auto _ : state) {
    const navstack::PathPrediction p = navstack::PredictPath(model, start, {10.0, 0.0}, obstacles);
    points += static_cast<long>(p.path_m.size());
    benchmark::DoNotOptimize(p.cue_heading_rad);
  }
  state.counters["predictions_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["path_points"] = static_cast<double>(points) / state.iterations();
}
BENCHMARK(BM_PredictPath10m)->Unit(benchmark::kMicrosecond);

std::string FortyRoomWorld() {
  std::ostringstream x;
  x << R"(<mujoco><option timestep="0.002"/><statistic extent="40" center="40 0 1.35"/><worldbody>
    <geom name="floor" type="plane" size="42 6 0.1" pos="40 0 0"/>)";
  auto box = [&](double cx, double cy, double sx, double sy) {
    x << "<geom type=\"box\" size=\"" << sx << " " << sy << " 1.35\" pos=\"" << cx << " " << cy
      << " 1.35\"/>";
  };
  for (int side : {1, -1}) {
    for (int i = 0; i < 20; ++i) {
      const double x0 = 4.0 * i;  // room spans x0..x0+4; door at x0+1.5..x0+2.5
      box(x0 + 0.75, side * 1.05, 0.75, 0.05);
      box(x0 + 3.25, side * 1.05, 0.75, 0.05);
      box(x0 + 2.0, side * 4.15, 2.0, 0.05);
      box(x0 + 0.05, side * 2.6, 0.05, 1.5);
    }
    box(80.05, side * 2.6, 0.05, 1.5);
  }
  box(-0.05, 0, 0.05, 1.1);
  box(80.05, 0, 0.05, 1.1);
  x << "</worldbody></mujoco>";
  return x.str();
}

void AvatarLoop(benchmark::State& state, sim::MjModelPtr model, Eigen::Vector2d start) {
  sim::MjDataPtr data = sim::MakeData(*model);
  belt_model::BeltGeometry geometry;
  belt_model::UserProfile profile;
  profile.cane = state.range(0) != 0;
  sim::AvatarOptions options;
  sim::Avatar avatar(*model, *data, options, geometry, profile, 1, {start, 0.0});
  for (auto _ : state) avatar.Step();
  state.counters["steps_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["geoms"] = model->ngeom;
  state.counters["realtime_x"] = benchmark::Counter(
      static_cast<double>(state.iterations()) * model->opt.timestep, benchmark::Counter::kIsRate);
}

void BM_AvatarDemoWorld(benchmark::State& state) {
  AvatarLoop(state,
             sim::LoadWorldWithAvatar(WAYFINDER_SOURCE_DIR "/worlds/demo/demo.xml", {}),
             {0.5, 0.3});
}
void BM_AvatarFortyRooms(benchmark::State& state) {
  AvatarLoop(state, sim::LoadModelFromString(sim::InjectAvatar(FortyRoomWorld(), {})), {0.5, 0.0});
}
// The walker walks straight down the corridor (into the far wall eventually, which is then a
// continuous contact). Arg: cane off/on.
BENCHMARK(BM_AvatarDemoWorld)->Arg(0)->Arg(1)->ArgName("cane")->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_AvatarFortyRooms)->Arg(0)->Arg(1)->ArgName("cane")->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
