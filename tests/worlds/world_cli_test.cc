// `wayfinder world build` and `world export` as a user runs them.
#include <gtest/gtest.h>

#include <fstream>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "tests/support/test_support.h"
#include "tests/worlds/corridor_truth.h"
#include "worlds/plan_truth.h"

namespace {

using wftest::RunWayfinder;

void ExpectOneLineError(const wftest::CommandResult& r, const std::string& needle) {
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_EQ(r.err.rfind("wayfinder: ", 0), 0u) << r.err;
  EXPECT_NE(r.err.find(needle), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
}

struct Inputs {
  std::filesystem::path dir, plan, truth;
};

Inputs WriteInputs(const std::string& name) {
  Inputs in;
  in.dir = wftest::FreshTempDir(name);
  const worlds::PlanTruth t = wftest::CorridorTruth();
  in.plan = in.dir / "plan.png";
  cv::imwrite(in.plan.string(), cv::Mat(t.image_height, t.image_width, CV_8UC1, cv::Scalar(255)));
  in.truth = in.dir / "plan_truth.json";
  worlds::WritePlanTruth(in.truth, t);
  return in;
}

TEST(WorldCli, BuildFromTruthThenExport) {
  const Inputs in = WriteInputs("cli_build");
  const auto out = in.dir / "world";
  const auto r = RunWayfinder({"world", "build", "--plan", in.plan.string(), "--truth", in.truth.string(),
                               "--out", out.string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(std::filesystem::exists(out / "world.xml"));
  EXPECT_TRUE(std::filesystem::exists(out / "occupancy.png"));
  EXPECT_TRUE(std::filesystem::exists(out / "occupancy.json"));
  EXPECT_TRUE(std::filesystem::exists(out / "sign_601.png"));
  for (const char* format : {"gltf", "obj"}) {
    const auto file = in.dir / (std::string("building.") + format);
    const auto e = RunWayfinder({"world", "export", "--world", (out / "world.xml").string(), "--format", format,
                                 "--out", file.string()});
    EXPECT_EQ(e.exit_code, 0) << e.err;
    EXPECT_GT(std::filesystem::file_size(file), 1000u) << format;
  }
  ExpectOneLineError(RunWayfinder({"world", "export", "--world", (out / "world.xml").string(), "--format", "fbx",
                                   "--out", (in.dir / "x.fbx").string()}),
                     "--format = \"fbx\": must be gltf or obj");
}

TEST(WorldCli, BadInputsAreOneLineErrorsWithExit2) {
  const Inputs in = WriteInputs("cli_bad");
  const auto out = (in.dir / "out").string();
  std::ofstream(in.dir / "text.png") << "hello";
  std::ofstream(in.dir / "empty.png");
  std::ofstream(in.dir / "graph.json") << R"({"nodes":[{"id":1,"name":"601","x":10,"y":10}],"edges":[]})";
  std::ofstream(in.dir / "far.json") << R"({"nodes":[{"id":1,"name":"601","x":10,"y":9000}],"edges":[]})";
  cv::Mat plan(300, 400, CV_8UC1, cv::Scalar(255));
  cv::rectangle(plan, {20, 20}, {380, 280}, cv::Scalar(0), 6);
  cv::imwrite((in.dir / "real.png").string(), plan);
  const auto real = (in.dir / "real.png").string(), graph = (in.dir / "graph.json").string();
  ExpectOneLineError(RunWayfinder({"world", "build", "--plan", (in.dir / "text.png").string(), "--annotations",
                                   graph, "--scale-m-per-px", "0.02", "--out", out}),
                     "not an image");
  ExpectOneLineError(RunWayfinder({"world", "build", "--plan", (in.dir / "empty.png").string(), "--annotations",
                                   graph, "--scale-m-per-px", "0.02", "--out", out}),
                     "not an image");
  ExpectOneLineError(RunWayfinder({"world", "build", "--plan", in.plan.string(), "--annotations", graph,
                                   "--scale-m-per-px", "0.02", "--out", out}),
                     "no dark lines");
  ExpectOneLineError(RunWayfinder({"world", "build", "--plan", real, "--annotations",
                                   (in.dir / "far.json").string(), "--scale-m-per-px", "0.02", "--out", out}),
                     "lies outside the 400x300 image");
  ExpectOneLineError(RunWayfinder({"world", "build", "--plan", real, "--annotations", graph, "--out", out}),
                     "--scale-m-per-px: missing");
  std::ofstream(in.dir / "junk.stl") << "solid nothing useful";
  ExpectOneLineError(RunWayfinder({"world", "build", "--plan", real, "--annotations", graph, "--scale-m-per-px",
                                   "0.02", "--mesh", (in.dir / "junk.stl").string() + ",1,1", "--out", out}),
                     "assimp cannot read mesh");
  ExpectOneLineError(RunWayfinder({"world", "build", "--plan", real, "--out", out}), "give --truth");
  EXPECT_FALSE(std::filesystem::exists(in.dir / "out" / "world.xml"));
  // The same small plan with a good scale builds.
  EXPECT_EQ(RunWayfinder({"world", "build", "--plan", real, "--annotations", graph, "--scale-m-per-px", "0.02",
                          "--out", out})
                .exit_code,
            0);
}

}  // namespace
