// `wayfinder render` as a user runs it: outputs on success, one-line errors and exit 2 on bad input.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "sensors/depth_io.h"
#include "tests/support/test_support.h"

namespace {

using wftest::RunWayfinder;

std::string Demo() { return (wftest::SourceDir() / "worlds/demo/demo.xml").string(); }

// One line on stderr, starting "wayfinder: ", containing `needle`.
void ExpectOneLineError(const wftest::CommandResult& r, const std::string& needle) {
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_EQ(r.err.rfind("wayfinder: ", 0), 0u) << r.err;
  EXPECT_NE(r.err.find(needle), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
}

TEST(RenderCli, WritesTheFourOutputsForTheDemoWorld) {
  const auto out = wftest::FreshTempDir("demo");
  const auto r = RunWayfinder({"render", "--world", Demo(), "--camera", "corridor", "--out", out.string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const cv::Mat rgb = cv::imread((out / "rgb.png").string(), cv::IMREAD_UNCHANGED);
  EXPECT_EQ(rgb.type(), CV_8UC3);
  EXPECT_EQ(rgb.cols, 640);
  const cv::Mat depth = sensors::ReadDepthPng(out / "depth.png", sensors::DepthScale::kMillimetres);
  EXPECT_EQ(depth.rows, 480);
  // The end wall is 11.55 m ahead of the camera (x = 12.0 - 0.5 - wall half thickness 0... face at 12.0).
  double lo = 0, hi = 0;
  cv::minMaxLoc(depth, &lo, &hi, nullptr, nullptr, depth > 0);
  EXPECT_GT(hi, 10.0);
  EXPECT_LT(hi, 12.5);
  EXPECT_TRUE(std::filesystem::exists(out / "depth_preview.png"));
  std::ifstream in(out / "intrinsics.json");
  const nlohmann::json k = nlohmann::json::parse(in);
  EXPECT_EQ(k["width"], 640);
  EXPECT_EQ(k["height"], 480);
  EXPECT_NEAR(k["fy"].get<double>(), 579.41125, 1e-4);
  EXPECT_EQ(k["depth_units_per_m"], 1000);
}

TEST(RenderCli, CameraPoseRendersTheSignFromTwoMetres) {
  const auto out = wftest::FreshTempDir("pose");
  // Sign plate at x = 6.45, face at y = 0.992, z = 1.5; stand 2 m away looking at it (+y).
  const auto r = RunWayfinder({"render", "--world", Demo(), "--camera-pose", "6.45,-1.008,1.5,90,0",
                               "--width", "320", "--height", "240", "--out", out.string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const cv::Mat depth = sensors::ReadDepthPng(out / "depth.png", sensors::DepthScale::kMillimetres);
  EXPECT_NEAR(depth.at<float>(120, 160), 2.0, 0.002);
}

TEST(RenderCli, BadInputGivesOneLineErrorsAndExit2) {
  const auto out = wftest::FreshTempDir("bad");
  ExpectOneLineError(RunWayfinder({"render", "--world", "/nope.xml", "--camera", "c", "--out", out.string()}),
                     "/nope.xml: world file not found");

  const auto malformed = out / "malformed.xml";
  std::ofstream(malformed) << "<mujoco><worldbody><geom size=</mujoco>";
  ExpectOneLineError(RunWayfinder({"render", "--world", malformed.string(), "--camera", "c", "--out",
                                   out.string()}),
                     malformed.string() + ": ");

  ExpectOneLineError(RunWayfinder({"render", "--world", Demo(), "--camera", "kitchen", "--out", out.string()}),
                     "camera \"kitchen\" not found; cameras: corridor, sign");

  ExpectOneLineError(RunWayfinder({"render", "--world", Demo(), "--camera", "corridor", "--width", "0",
                                   "--out", out.string()}),
                     "--width = 0: must be in [1, 4096] pixels");
  ExpectOneLineError(RunWayfinder({"render", "--world", Demo(), "--camera", "corridor", "--height",
                                   "100000", "--out", out.string()}),
                     "--height = 100000: must be in [1, 4096] pixels");
  ExpectOneLineError(RunWayfinder({"render", "--world", Demo(), "--camera-pose", "1,2,3", "--out", out.string()}),
                     "--camera-pose = \"1,2,3\": expected x,y,z,yaw,pitch");

  // Nothing was written by the failed runs.
  EXPECT_FALSE(std::filesystem::exists(out / "rgb.png"));
}

// Every numeric flag is finite and in range, checked before the world loads: a NaN pose once rendered
// and wrote `null` into intrinsics.json.
TEST(RenderCli, NonFiniteOrOutOfRangeNumbersNameTheFlag) {
  const auto out = wftest::FreshTempDir("numbers");
  const auto pose = [&](const std::string& p) {
    return RunWayfinder({"render", "--world", Demo(), "--camera-pose", p, "--out", out.string()});
  };
  ExpectOneLineError(pose("nan,0,1.5,0,0"), "--camera-pose = \"nan,0,1.5,0,0\": x = nan: must be in [-10000, 10000] m");
  ExpectOneLineError(pose("0,-inf,1.5,0,0"), "y = -inf: must be in [-10000, 10000] m");
  ExpectOneLineError(pose("0,0,1e300,0,0"), "z = 1e+300: must be in [-10000, 10000] m");
  ExpectOneLineError(pose("0,0,1.5,NAN,0"), "yaw = nan: must be in [-360, 360] degrees");
  ExpectOneLineError(pose("0,0,1.5,0,91"), "pitch = 91: must be in [-90, 90] degrees");
  ExpectOneLineError(pose("0,0,1.5,0,0,"), "expected x,y,z,yaw,pitch");
  ExpectOneLineError(pose("0,0,1.5x,0,0"), "expected x,y,z,yaw,pitch");
  for (const char* fovy : {"nan", "inf", "0", "0.5", "175", "-45"}) {
    const auto r = RunWayfinder({"render", "--world", Demo(), "--camera-pose", "6.45,-1.0,1.5,90,0", "--fovy-deg",
                                 fovy, "--out", out.string()});
    EXPECT_EQ(r.exit_code, 2) << fovy << ": " << r.err;
    EXPECT_NE(r.err.find("--fovy-deg"), std::string::npos) << fovy << ": " << r.err;
  }
  ExpectOneLineError(RunWayfinder({"render", "--world", Demo(), "--camera-pose", "6.45,-1.0,1.5,90,0", "--fovy-deg",
                                   "0.5", "--out", out.string()}),
                     "--fovy-deg = 0.5: must be in [1, 170] degrees");
  ExpectOneLineError(RunWayfinder({"render", "--world", Demo(), "--camera", "corridor", "--width", "-3", "--out",
                                   out.string()}),
                     "--width = -3: must be in [1, 4096] pixels");
  EXPECT_FALSE(std::filesystem::exists(out / "intrinsics.json"));
  // The ends of each range are accepted: straight down from 10 km up a 1-degree view, and every number
  // in intrinsics.json is finite.
  const auto edge = RunWayfinder({"render", "--world", Demo(), "--camera-pose", "10000,-10000,10000,-360,-90",
                                  "--fovy-deg", "1", "--width", "64", "--height", "48", "--out", out.string()});
  ASSERT_EQ(edge.exit_code, 0) << edge.err;
  std::ifstream in(out / "intrinsics.json");
  const nlohmann::json k = nlohmann::json::parse(in);
  for (const char* key : {"fx", "fy", "cx", "cy", "znear_m", "zfar_m"}) {
    ASSERT_TRUE(k[key].is_number()) << key << " = " << k[key];
  }
  EXPECT_NEAR(k["fy"].get<double>(), 24.0 / std::tan(0.5 * M_PI / 180.0), 1e-6 * k["fy"].get<double>());
  for (const auto& row : k["T_world_camera"]) {
    for (const auto& v : row) EXPECT_TRUE(v.is_number()) << k["T_world_camera"];
  }
}

TEST(RenderCli, UnwritableOutputFolderFailsBeforeWritingAnything) {
  const auto dir = wftest::FreshTempDir("ro");
  const auto blocker = dir / "file";
  std::ofstream(blocker) << "x";
  // A folder path under a regular file can never be created, even as root.
  const auto r = RunWayfinder({"render", "--world", Demo(), "--camera", "corridor", "--out",
                               (blocker / "out").string()});
  ExpectOneLineError(r, "cannot create output folder");
}

TEST(Cli, HelpListsSubcommandsAndUnknownOnesFail) {
  const auto help = RunWayfinder({"--help"});
  EXPECT_EQ(help.exit_code, 0);
  EXPECT_NE(help.out.find("render"), std::string::npos) << help.out;
  const auto render_help = RunWayfinder({"render", "--help"});
  EXPECT_EQ(render_help.exit_code, 0);
  EXPECT_NE(render_help.out.find("--camera-pose"), std::string::npos);
  EXPECT_EQ(RunWayfinder({"frobnicate"}).exit_code, 2);
  EXPECT_EQ(RunWayfinder({"render", "--world"}).exit_code, 2);
}

}  // namespace
