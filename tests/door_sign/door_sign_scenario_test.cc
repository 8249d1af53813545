// The scenario key sensors.head_camera: on by default, on/off (YAML booleans), anything else an error
// naming the key; off only with a localisation mode that reads no signs (the default, full, does).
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
  EXPECT_FALSE(LoadScenario(Write("sensors: {head_camera: off}\nlocalization: vo+plan\n")).head_camera);
  EXPECT_FALSE(
      LoadScenario(Write("sensors: {width: 320, height: 240, head_camera: false}\nlocalization: oracle\n")).head_camera);
}

TEST(HeadCameraKey, OffWithTheDefaultFullLocalisationIsAnErrorNamingBoth) {
  EXPECT_EQ(LoadScenario(Write("")).localization, "full");
  try {
    LoadScenario(Write("sensors: {head_camera: off}\n"));
    FAIL() << "no throw";
  } catch (const wf::InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("localization: full"), std::string::npos) << what;
    EXPECT_NE(what.find("sensors.head_camera"), std::string::npos) << what;
  }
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
