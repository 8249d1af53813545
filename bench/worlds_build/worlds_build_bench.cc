// World building figures for a GENERATED 40-room floor (double-loaded corridor, seed 1, solid walls):
// generation + building model + MJCF writing, MuJoCo load time, geom count, and RGB+depth FPS at
// 640x480 from a corridor viewpoint (a corridor end, looking along the corridor).
//
//   build/bench/worlds_build_bench --benchmark_out=worlds.json --benchmark_out_format=json
//
// The render benchmark reports wall time per frame and the whole process's CPU time per frame
// (`cpu_ms_per_frame`, from getrusage: llvmpipe's rasteriser threads included), since the machine
// may be shared. Arg `mesh_walls`: 1 = the writer's batched visual wall meshes (default), 0 = one
// textured box per wall (MjcfOptions::visual_wall_meshes = false), for before/after in one run.
#include <benchmark/benchmark.h>
#include <sys/resource.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <map>

#include "sim/mujoco_model.h"
#include "sim/rgbd_renderer.h"
#include "worlds/building.h"
#include "worlds/mjcf_writer.h"
#include "worlds/plan_generator.h"

namespace {

worlds::PlanGeneratorOptions FortyRooms() {
  worlds::PlanGeneratorOptions o;
  o.seed = 1;
  o.layout = "double";
  o.rooms = 40;
  return o;
}

const worlds::PlanTruth& Truth() {
  static const worlds::PlanTruth truth = worlds::GeneratePlan(FortyRooms()).truth;
  return truth;
}

std::filesystem::path WorldDir(bool mesh_walls, int texture_px = worlds::MjcfOptions{}.texture_px) {
  static std::map<std::pair<bool, int>, std::filesystem::path> dirs;
  std::filesystem::path& dir = dirs[{mesh_walls, texture_px}];
  if (dir.empty()) {
    dir = std::filesystem::temp_directory_path() / ("wayfinder_worlds_bench_" +
                                                    std::string(mesh_walls ? "mesh_" : "boxes_") +
                                                    std::to_string(texture_px));
    std::filesystem::create_directories(dir);
    worlds::MjcfOptions o;
    o.visual_wall_meshes = mesh_walls;
    o.texture_px = texture_px;
    worlds::WriteMjcfWorld(worlds::BuildingModel::FromTruth(Truth()), dir, o);
  }
  return dir;
}

double ProcessCpuSeconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_utime.tv_sec + u.ru_stime.tv_sec + 1e-6 * (u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

void BM_GenerateBuildWrite(benchmark::State& state) {
  const auto dir = std::filesystem::temp_directory_path() / "wayfinder_worlds_bench_gen";
  worlds::MjcfSummary s;
  for (auto _ : state) {
    const worlds::GeneratedPlan plan = worlds::GeneratePlan(FortyRooms());
    s = worlds::WriteMjcfWorld(worlds::BuildingModel::FromTruth(plan.truth), dir);
  }
  state.counters["geoms"] = s.geoms;
  state.counters["wall_boxes"] = s.wall_boxes;
}

void BM_BuildAndWriteMjcf(benchmark::State& state) {
  const auto dir = std::filesystem::temp_directory_path() / "wayfinder_worlds_bench_write";
  worlds::MjcfOptions o;
  o.visual_wall_meshes = state.range(0) != 0;
  worlds::MjcfSummary s;
  for (auto _ : state) s = worlds::WriteMjcfWorld(worlds::BuildingModel::FromTruth(Truth()), dir, o);
  state.counters["geoms"] = s.geoms;
  state.counters["wall_boxes"] = s.wall_boxes;
}

void BM_MujocoLoad(benchmark::State& state) {
  const auto xml = WorldDir(state.range(0) != 0) / "world.xml";
  int ngeom = 0;
  for (auto _ : state) {
    sim::MjModelPtr m = sim::LoadModelFromFile(xml);
    ngeom = m->ngeom;
  }
  state.counters["geoms"] = ngeom;
}

// Renders `xml` from `T` at 640x480 without shadows (the settings of the avatar's cameras).
void RenderLoop(benchmark::State& state, const std::filesystem::path& xml, const Eigen::Isometry3d& T) {
  sim::MjModelPtr m = sim::LoadModelFromFile(xml);
  sim::MjDataPtr d = sim::MakeData(*m);
  mj_forward(m.get(), d.get());
  sim::RenderOptions o;
  o.width = 640;
  o.height = 480;
  o.shadows = false;
  sim::EglOptions egl;
  egl.log_choice = false;
  auto r = sim::RgbdRenderer::Create(*m, o, egl);
  const double cpu0 = ProcessCpuSeconds();
  for (auto _ : state) {
    sensors::RgbdFrame f = r->RenderPose(*d, T, 45.0 * M_PI / 180.0);
    benchmark::DoNotOptimize(f.depth_m.data);
  }
  const double cpu = ProcessCpuSeconds() - cpu0;
  state.counters["fps"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["cpu_ms_per_frame"] = 1e3 * cpu / std::max<double>(1.0, static_cast<double>(state.iterations()));
  state.counters["geoms"] = m->ngeom;
  state.SetLabel(r->egl().description());
}

Eigen::Isometry3d CorridorView() {
  // At the first corridor end of the truth's graph, looking along its centre-line segment.
  const worlds::PlanTruth& t = Truth();
  Eigen::Vector2d from = t.PixelToWorld(t.graph_nodes[0].px), to = from + Eigen::Vector2d(1, 0);
  for (const auto& e : t.graph_edges) {
    const int other = e.a == 0 ? e.b : (e.b == 0 ? e.a : -1);
    if (other >= 0 && t.graph_nodes[other].kind != "anchor" && t.graph_nodes[other].kind != "landmark") {
      to = t.PixelToWorld(t.graph_nodes[other].px);
      break;
    }
  }
  const double yaw = std::atan2(to.y() - from.y(), to.x() - from.x());
  return sim::CameraPoseFromYawPitch({from.x(), from.y(), 1.6}, yaw, -0.1);
}

void BM_RenderCorridor(benchmark::State& state) {
  RenderLoop(state, WorldDir(state.range(0) != 0, static_cast<int>(state.range(1))) / "world.xml", CorridorView());
}

// The demo world's own corridor view (its camera "corridor"), as a reference measured in the same run.
void BM_RenderDemoWorld(benchmark::State& state) {
  sim::MjModelPtr m = sim::LoadModelFromFile(WAYFINDER_SOURCE_DIR "/worlds/demo/demo.xml");
  sim::MjDataPtr d = sim::MakeData(*m);
  mj_forward(m.get(), d.get());
  const int cam = sim::RequireId(*m, mjOBJ_CAMERA, "corridor");
  Eigen::Matrix3d R_mj;
  for (int i = 0; i < 9; ++i) R_mj(i / 3, i % 3) = d->cam_xmat[9 * cam + i];
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = R_mj * Eigen::Vector3d(1.0, -1.0, -1.0).asDiagonal();
  T.translation() = Eigen::Map<const Eigen::Vector3d>(d->cam_xpos + 3 * cam);
  RenderLoop(state, WAYFINDER_SOURCE_DIR "/worlds/demo/demo.xml", T);
}

// Any world file given in WF_BENCH_WORLD, from the corridor view (for experiments on the writer).
void BM_RenderWorldFile(benchmark::State& state) {
  RenderLoop(state, std::getenv("WF_BENCH_WORLD"), CorridorView());
}

BENCHMARK(BM_GenerateBuildWrite)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_BuildAndWriteMjcf)->Arg(1)->Arg(0)->ArgName("mesh_walls")->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_MujocoLoad)->Arg(1)->Arg(0)->ArgName("mesh_walls")->Unit(benchmark::kMillisecond)->UseRealTime();
// Args: mesh_walls (1 batched visual meshes, 0 one drawn box per wall), texture_px of wall and floor.
BENCHMARK(BM_RenderCorridor)->Args({1, 512})->Args({0, 512})->Args({1, 256})->ArgNames({"mesh_walls", "texture_px"})
    ->Unit(benchmark::kMillisecond)->MinTime(2.0)->UseRealTime();
BENCHMARK(BM_RenderDemoWorld)->Unit(benchmark::kMillisecond)->MinTime(2.0)->UseRealTime();

// Registered only when WF_BENCH_WORLD names a world file.
const bool kWorldFile = std::getenv("WF_BENCH_WORLD") &&
                        benchmark::RegisterBenchmark("BM_RenderWorldFile", BM_RenderWorldFile)
                            ->Unit(benchmark::kMillisecond)->MinTime(2.0)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
