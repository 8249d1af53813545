// Conformance of the simulator's source (EGL), bare and through the Kinect model.
#include <random>

#include "sensors/kinect_model.h"
#include "sim/mujoco_model.h"
#include "sim/rendered_rgbd_source.h"
#include "tests/conformance/conformance.h"
#include "tests/support/test_support.h"

namespace conformance {
namespace {

constexpr char kRoom[] = R"(
<mujoco>
  <statistic extent="10" center="0 0 1"/>
  <visual><map znear="0.01" zfar="5"/></visual>
  <worldbody>
    <light pos="0 0 3" dir="0 0 -1"/>
    <geom type="box" size="0.05 6 6" pos="3.5 0 1" rgba="0.6 0.6 0.6 1"/>
    <geom type="box" size="0.2 0.2 0.2" pos="1.6 0.3 1" rgba="1 0 0 1"/>
    <camera name="front" pos="0 0 1" xyaxes="0 -1 0 0 0 1" fovy="45"/>
  </worldbody>
</mujoco>)";

const mjModel& Room() {
  static sim::MjModelPtr model = sim::LoadModelFromString(kRoom);
  return *model;
}

std::unique_ptr<sensors::RgbdSource> Sim() {
  sim::RenderedSourceOptions o;
  o.max_frames = 4;
  o.render.shadows = false;
  return std::make_unique<sim::RenderedRgbdSource>(Room(), "front", o);
}

INSTANTIATE_TEST_SUITE_P(
    Sim, RgbdSourceConformance,
    ::testing::Values(
        SourceCase{"sim_rendered", [](std::string*) { return Sim(); }, 4},
        SourceCase{"sim_with_kinect_model",
                   [](std::string*) -> std::unique_ptr<sensors::RgbdSource> {
                     return std::make_unique<sensors::KinectModelSource>(
                         Sim(), sensors::KinectModelOptions{}, std::mt19937(2));
                   },
                   4}),
    [](const auto& info) { return info.param.name; });

}  // namespace
}  // namespace conformance
