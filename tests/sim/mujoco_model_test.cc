#include "sim/mujoco_model.h"

#include <gtest/gtest.h>

#include "common/error.h"
#include "tests/support/test_support.h"

namespace sim {
namespace {

constexpr char kTwoCameras[] = R"(
<mujoco>
  <worldbody>
    <geom type="plane" size="5 5 0.1"/>
    <camera name="front" pos="0 0 1"/>
    <camera name="side" pos="1 0 1"/>
  </worldbody>
</mujoco>)";

TEST(MujocoModel, LoadsInlineXmlAndFindsCameras) {
  MjModelPtr m = LoadModelFromString(kTwoCameras);
  ASSERT_TRUE(m);
  EXPECT_EQ(m->ncam, 2);
  EXPECT_EQ(RequireId(*m, mjOBJ_CAMERA, "side"), 1);
}

TEST(MujocoModel, UnknownCameraListsTheCamerasThatExist) {
  MjModelPtr m = LoadModelFromString(kTwoCameras);
  try {
    RequireId(*m, mjOBJ_CAMERA, "back");
    FAIL();
  } catch (const wf::InputError& e) {
    EXPECT_STREQ(e.what(), "camera \"back\" not found; cameras: front, side");
  }
}

TEST(MujocoModel, MalformedXmlIsAnInputErrorOnOneLine) {
  try {
    LoadModelFromString("<mujoco><worldbody><geom type=\"box\" size=\"1 1\"</worldbody>");
    FAIL();
  } catch (const wf::InputError& e) {
    const std::string what = e.what();
    EXPECT_EQ(what.find('\n'), std::string::npos) << what;
    EXPECT_EQ(what.rfind("inline model: ", 0), 0u) << what;
  }
}

TEST(MujocoModel, MissingFileIsNamed) {
  try {
    LoadModelFromFile("/nonexistent/world.xml");
    FAIL();
  } catch (const wf::InputError& e) {
    EXPECT_STREQ(e.what(), "/nonexistent/world.xml: world file not found");
  }
}

TEST(MujocoModel, MujocoErrorsThrowInsteadOfExiting) {
  InstallMujocoErrorHandlers();
  EXPECT_THROW(mju_error("deliberate"), MujocoError);
}

TEST(MujocoModel, ShippedDemoWorldLoadsWithPinnedExtent) {
  MjModelPtr m = LoadModelFromFile(wftest::SourceDir() / "worlds/demo/demo.xml");
  EXPECT_DOUBLE_EQ(m->stat.extent, 10.0);
  EXPECT_GE(RequireId(*m, mjOBJ_CAMERA, "corridor"), 0);
  EXPECT_GE(RequireId(*m, mjOBJ_TEXTURE, "sign_601_tex"), 0);
}

}  // namespace
}  // namespace sim
