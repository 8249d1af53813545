// The scenario key sensors.head_camera: on by default, on/off (YAML booleans), anything else an error
// naming the key.
#include <gtest/gtest.h>

#include <fstream>

#include "common/error.h"
#include "scenarios/scenario.h"
#include "tests/support/test_support.h"

namespace scenarios {
namespace {

std::filesystem::path Write(const std::string& sensors) {
  const std::filesystem::path p = wftest::FreshTempDir("door_sign_scenario") / "s.yaml";
  std::ofstream(p) << "world:\n  generate: {seed: 2, layout: double, rooms: 20}\n"
                      "start: {x: 64.2, y: 8.95, heading_deg: 180}\ngoal: \"603\"\n"
                   << sensors;
  return p;
}

TEST(HeadCameraKey, OnByDefaultAndSwitchedOffByTheKey) {
  EXPECT_TRUE(LoadScenario(Write("")).head_camera);
  EXPECT_TRUE(LoadScenario(Write("sensors: {head_camera: on}\n")).head_camera);
  EXPECT_FALSE(LoadScenario(Write("sensors: {head_camera: off}\n")).head_camera);
  EXPECT_FALSE(LoadScenario(Write("sensors: {width: 320, height: 240, head_camera: false}\n")).head_camera);
}

TEST(HeadCameraKey, AnythingElseIsAnErrorNamingTheKey) {
  try {
    LoadScenario(Write("sensors: {head_camera: sometimes}\n"));
    FAIL() << "no throw";
  } catch (const wf::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("sensors.head_camera"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace scenarios
