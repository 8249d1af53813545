// RGB+depth frames per second through the full path a sensor source uses: mjv_updateScene, mjr_render,
// mjr_readPixels of colour and depth, row flip and depth linearisation. One EGL context, one thread.
//
//   build/bench/render_bench --benchmark_out=render.json --benchmark_out_format=json
//
// Worlds: the shipped demo (corridor, ~15 geoms) and a room of 300 boxes from a fixed seed.
#include <benchmark/benchmark.h>

#include <cstdio>
#include <random>
#include <sstream>

#include "sim/mujoco_model.h"
#include "sim/rgbd_renderer.h"

namespace {

std::string BoxesWorld(int count) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> xy(-9.0, 9.0), size(0.1, 0.5);
  std::ostringstream xml;
  xml << R"(<mujoco><statistic extent="10" center="0 0 1"/><visual><map znear="0.01" zfar="5"/>
    <quality shadowsize="1024" offsamples="0"/></visual>
    <asset><texture name="t" type="2d" builtin="checker" width="256" height="256" rgb1=".6 .6 .6"
      rgb2=".4 .4 .4"/><material name="m" texture="t" texrepeat="8 8"/></asset><worldbody>
    <light pos="0 0 4" dir="0 0 -1" castshadow="true"/><light pos="5 5 4" dir="0 0 -1"/>
    <geom type="plane" size="10 10 1" material="m"/>)";
  for (int i = 0; i < count; ++i) {
    const double s = size(rng);
    xml << "<geom type=\"box\" size=\"" << s << " " << s << " " << s << "\" pos=\"" << xy(rng) << " "
        << xy(rng) << " " << s << "\" rgba=\"" << (i % 7) / 7.0 << " 0.5 " << (i % 3) / 3.0
        << " 1\"/>";
  }
  xml << R"(<camera name="view" pos="-9.5 -9.5 1.5" xyaxes="0.7071 -0.7071 0 0.1 0.1 0.99"/>
    </worldbody></mujoco>)";
  return xml.str();
}

void RenderLoop(benchmark::State& state, sim::MjModelPtr model, const char* camera) {
  sim::RenderOptions options;
  options.width = static_cast<int>(state.range(0));
  options.height = options.width * 3 / 4;
  options.shadows = state.range(1) != 0;
  sim::EglOptions egl;
  egl.log_choice = false;
  sim::MjDataPtr data = sim::MakeData(*model);
  mj_forward(model.get(), data.get());
  auto renderer = sim::RgbdRenderer::Create(*model, options, egl);
  const int cam = sim::RequireId(*model, mjOBJ_CAMERA, camera);
  for (auto _ : state) {
    sensors::RgbdFrame f = renderer->RenderCamera(*data, cam);
    benchmark::DoNotOptimize(f.depth_m.data);
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["fps"] = benchmark::Counter(static_cast<double>(state.iterations()),
                                             benchmark::Counter::kIsRate);
  state.counters["geoms"] = model->ngeom;
  state.SetLabel(renderer->egl().description());
}

void BM_DemoWorld(benchmark::State& state) {
  RenderLoop(state, sim::LoadModelFromFile(WAYFINDER_SOURCE_DIR "/worlds/demo/demo.xml"), "corridor");
}
void BM_Boxes300(benchmark::State& state) {
  RenderLoop(state, sim::LoadModelFromString(BoxesWorld(300)), "view");
}

// Args: width (height = 3/4 width), shadows on/off.
BENCHMARK(BM_DemoWorld)->ArgsProduct({{640, 320}, {1, 0}})->ArgNames({"width", "shadows"})
    ->Unit(benchmark::kMillisecond)->MinTime(2.0)->UseRealTime();
BENCHMARK(BM_Boxes300)->ArgsProduct({{640, 320}, {1, 0}})->ArgNames({"width", "shadows"})
    ->Unit(benchmark::kMillisecond)->MinTime(2.0)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
