// World building figures for a 40-room floor (a double-loaded corridor, 20 rooms of 4 m a side,
// made here programmatically): building model + MJCF writing, MuJoCo load time, geom count, and
// RGB+depth FPS at 640x480 from a corridor viewpoint.
//
//   build/bench/worlds_build_bench --benchmark_out=worlds.json --benchmark_out_format=json
#include <benchmark/benchmark.h>

#include <filesystem>

#include "sim/mujoco_model.h"
#include "sim/rgbd_renderer.h"
#include "worlds/building.h"
#include "worlds/mjcf_writer.h"

namespace {

constexpr int kRoomsPerSide = 20;

worlds::PlanTruth FortyRooms() {
  worlds::PlanTruth t;
  t.scale_m_per_px = 0.02;
  t.image_width = 4200;
  t.image_height = 600;
  t.layout = "double";
  t.wall_style = "solid";
  const double L = 4.0 * kRoomsPerSide;
  const auto px = [&](double x, double y) { return t.WorldToPixel({x, y}); };
  const auto wall = [&](double x0, double y0, double x1, double y1) {
    t.walls.push_back({px(x0, y0), px(x1, y1), 0.15 / t.scale_m_per_px});
  };
  wall(0, 4, L, 4);
  wall(0, 7, L, 7);
  wall(0, 0, L, 0);
  wall(0, 11, L, 11);
  wall(0, 0, 0, 11);
  wall(L, 0, L, 11);
  int id = 0;
  for (int i = 0; i < kRoomsPerSide; ++i) {
    if (i > 0) {
      wall(4.0 * i, 0, 4.0 * i, 4);
      wall(4.0 * i, 7, 4.0 * i, 11);
    }
    for (int side = 0; side < 2; ++side) {
      const double x = 4.0 * i + 2.0, y = side == 0 ? 4.0 : 7.0;
      worlds::Door d;
      d.id = id++;
      d.hinge_px = px(x - 0.45, y);
      d.latch_px = px(x + 0.45, y);
      d.width_px = 45;
      d.room = std::to_string(601 + side * kRoomsPerSide + i);
      d.anchor_px = px(x, 5.5);
      t.doors.push_back(d);
      const double y0 = side == 0 ? 0.0 : 7.0;
      t.rooms.push_back({d.room, {px(4.0 * i, y0), px(4.0 * i + 4, y0), px(4.0 * i + 4, y0 + 4), px(4.0 * i, y0 + 4)},
                         px(x, y0 + 2), d.id});
    }
  }
  return t;
}

const std::filesystem::path& WorldDir() {
  static const std::filesystem::path dir = [] {
    auto d = std::filesystem::temp_directory_path() / "wayfinder_worlds_bench";
    std::filesystem::create_directories(d);
    worlds::WriteMjcfWorld(worlds::BuildingModel::FromTruth(FortyRooms()), d);
    return d;
  }();
  return dir;
}

void BM_BuildAndWriteMjcf(benchmark::State& state) {
  const worlds::PlanTruth truth = FortyRooms();
  const auto dir = std::filesystem::temp_directory_path() / "wayfinder_worlds_bench_write";
  worlds::MjcfSummary s;
  for (auto _ : state) {
    s = worlds::WriteMjcfWorld(worlds::BuildingModel::FromTruth(truth), dir);
  }
  state.counters["geoms"] = s.geoms;
  state.counters["wall_boxes"] = s.wall_boxes;
}

void BM_MujocoLoad(benchmark::State& state) {
  const auto xml = WorldDir() / "world.xml";
  int ngeom = 0;
  for (auto _ : state) {
    sim::MjModelPtr m = sim::LoadModelFromFile(xml);
    ngeom = m->ngeom;
  }
  state.counters["geoms"] = ngeom;
}

void BM_RenderCorridor(benchmark::State& state) {
  sim::MjModelPtr m = sim::LoadModelFromFile(WorldDir() / "world.xml");
  sim::MjDataPtr d = sim::MakeData(*m);
  mj_forward(m.get(), d.get());
  sim::RenderOptions o;
  o.width = 640;
  o.height = 480;
  o.shadows = false;
  sim::EglOptions egl;
  egl.log_choice = false;
  auto r = sim::RgbdRenderer::Create(*m, o, egl);
  // At the west end of the corridor, looking down its 80 m length.
  const Eigen::Isometry3d T = sim::CameraPoseFromYawPitch({1.0, 5.5, 1.6}, 0.0, -0.1);
  for (auto _ : state) {
    sensors::RgbdFrame f = r->RenderPose(*d, T, 45.0 * M_PI / 180.0);
    benchmark::DoNotOptimize(f.depth_m.data);
  }
  state.counters["fps"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["geoms"] = m->ngeom;
  state.SetLabel(r->egl().description());
}

BENCHMARK(BM_BuildAndWriteMjcf)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_MujocoLoad)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_RenderCorridor)->Unit(benchmark::kMillisecond)->MinTime(2.0)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
