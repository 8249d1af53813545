// `wayfinder world build` and `world export` as a user runs them.
#include <gtest/gtest.h>

#include <fstream>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "tests/support/test_support.h"
#include "tests/worlds/corridor_truth.h"
#include "worlds/annotations.h"
#include "worlds/building.h"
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

// ---- Annotations of real plans: strict reading, and edges that decide which room a door serves ----

// "{" + nodes, by appending: GCC 12 warns falsely (-Wrestrict) about "literal" + std::string.
std::string Braced(const std::string& nodes) {
  std::string s = "{";
  s += nodes;
  return s;
}

// A 400x300 px plan at 0.02 m/px: an outer rectangle and a wall at u = 200 between rooms 601 (left)
// and 602 (right).
std::filesystem::path TwoRoomPlan(const std::filesystem::path& dir) {
  cv::Mat plan(300, 400, CV_8UC1, cv::Scalar(255));
  cv::rectangle(plan, {20, 20}, {380, 280}, cv::Scalar(0), 6);
  cv::line(plan, {200, 20}, {200, 280}, cv::Scalar(0), 6);
  const auto path = dir / "two_rooms.png";
  cv::imwrite(path.string(), plan);
  return path;
}

TEST(WorldCli, AnnotationsAreReadStrictlyWithJsonPaths) {
  const auto dir = wftest::FreshTempDir("ann_strict");
  const std::string plan = TwoRoomPlan(dir).string();
  const std::string nodes =
      R"("nodes":[{"id":1,"name":"601","x":100,"y":150},{"id":2,"name":"602","x":300,"y":150},)"
      R"({"id":3,"name":"601_door","x":200,"y":150}])";
  int k = 0;
  const auto expect = [&](const std::string& json, const std::string& message) {
    std::filesystem::path file = dir / "g";
    file += std::to_string(k++);
    file += ".json";
    std::ofstream(file) << json;
    ExpectOneLineError(RunWayfinder({"world", "build", "--plan", plan, "--annotations", file.string(),
                                     "--scale-m-per-px", "0.02", "--out", (dir / "out").string()}),
                       file.string() + ": " + message);
  };
  expect(Braced(nodes) + R"(,"edges":"garbage"})", "edges: expected a list");
  expect(Braced(nodes) + R"(,"edges":[{"id_1":1,"id_2":3},{"id_1":3,"id_2":999}]})",
         "edges[1].id_2: 999: no node with this id");
  expect(Braced(nodes) + R"(,"edges":[{"id_1":3}]})", "edges[0].id_2: missing");
  expect(Braced(nodes) + R"(,"edges":[{"id_1":3,"id_2":2,"weight":1}]})", "edges[0].weight: unknown key");
  expect(Braced(nodes) + R"(,"edges":[{"id_1":"3","id_2":2}]})", "edges[0].id_1: expected an integer");
  expect(Braced(nodes) + R"(,"edges":[{"id_1":3,"id_2":3}]})",
         "edges[0]: id_1 = id_2 = 3: an edge joins two different nodes");
  expect(Braced(nodes) + R"(,"edges":[],"scale":"abc"})", "scale: expected [a, b], two positive numbers");
  expect(Braced(nodes) + R"(,"edges":[],"scale":2})", "scale: expected [a, b], two positive numbers");
  expect(Braced(nodes) + R"(,"edges":[],"scale":[1,"abc"]})", "scale[1]: expected a number");
  expect(Braced(nodes) + R"(,"edges":[],"scale":[0,1]})", "scale[0]: 0: must be > 0");
  expect(Braced(nodes) + R"(,"edges":[],"scael":2})", "scael: unknown key (expected nodes, edges, scale)");
  expect(Braced(nodes) + "}", "edges: missing");
  expect(R"({"nodes":[],"edges":[]})", "nodes: empty");
  expect(R"({"nodes":[{"id":1,"name":"601","x":"100","y":150}],"edges":[]})", "nodes[0].x: expected a number");
  expect(R"({"nodes":[{"id":1.5,"name":"601","x":100,"y":150}],"edges":[]})", "nodes[0].id: expected an integer");
  expect(R"({"nodes":[{"id":4294967297,"name":"601","x":100,"y":150}],"edges":[]})",
         "nodes[0].id: expected an integer in [-2147483648, 2147483647]");
  expect(R"({"nodes":[{"id":1,"name":"","x":100,"y":150}],"edges":[]})", "nodes[0].name: must not be empty");
  expect(R"({"nodes":[{"id":1,"name":"601","x":100,"y":150,"z":0}],"edges":[]})", "nodes[0].z: unknown key");
  expect(R"({"nodes":[{"id":1,"name":"601","x":100,"y":150},{"id":1,"name":"602","x":300,"y":150}],"edges":[]})",
         "nodes[1].id: 1: already used by nodes[0] (\"601\" at (100, 150)); node ids must be unique");
  expect(R"({"nodes":[{"id":1,"name":"601","x":100,"y":1e999}],"edges":[]})", "not valid JSON");
  expect(R"({"nodes":[{"id":1,"name":"601","x":100,"y":300}],"edges":[]})",
         "nodes[0] (\"601\") at (100, 300) px lies outside the 400x300 image");
  expect(R"({"nodes":[{"id":1,"name":"601","x":-0.5,"y":10}],"edges":[]})",
         "nodes[0] (\"601\") at (-0.5, 10) px lies outside the 400x300 image");
  expect("[1, 2]", "expected an object");
  EXPECT_FALSE(std::filesystem::exists(dir / "out" / "world.xml"));
}

// The door node is named for room 601 but the graph joins it to room 602: the edge decides, so the
// sign beside it reads 602 and the door faces away from 602. Without the edge the name decides.
TEST(WorldCli, EdgesDecideWhichRoomADoorServes) {
  const auto dir = wftest::FreshTempDir("ann_edges");
  const auto plan = TwoRoomPlan(dir);
  const std::string nodes =
      R"("nodes":[{"id":1,"name":"601","x":100,"y":150},{"id":2,"name":"602","x":300,"y":150},)"
      R"({"id":3,"name":"601_door","x":200,"y":150},{"id":3,"name":"601_door","x":200,"y":150},)"
      R"({"id":4,"name":"hallway","x":250,"y":60}])";
  std::ofstream(dir / "by_edge.json")
      << "{" << nodes << R"(,"edges":[{"id_1":3,"id_2":2},{"id_1":2,"id_2":3},{"id_1":3,"id_2":4}],"scale":[0.5,1]})";
  std::ofstream(dir / "by_name.json") << "{" << nodes << R"(,"edges":[{"id_1":3,"id_2":4}]})";

  const worlds::PlanAnnotations a = worlds::ReadPlanAnnotations(dir / "by_edge.json");
  ASSERT_EQ(a.nodes.size(), 4u);
  EXPECT_EQ(a.repeated_nodes, 1);
  EXPECT_EQ(a.edges.size(), 2u);
  EXPECT_EQ(a.repeated_edges, 1);
  ASSERT_TRUE(a.scale.has_value());
  EXPECT_EQ(*a.scale, Eigen::Vector2d(0.5, 1.0));
  const auto doors = worlds::AssignDoors(a);
  ASSERT_EQ(doors.size(), 1u);
  EXPECT_EQ(doors[0].room, "602");
  EXPECT_EQ(doors[0].by, worlds::DoorAssignment::By::kEdge);
  EXPECT_TRUE(doors[0].name_disagrees);

  const auto b = worlds::BuildingModel::FromPlanImage(plan, a, 0.02);
  ASSERT_EQ(b.doors().size(), 1u);
  EXPECT_EQ(b.doors()[0].room, "602");
  // Room 602 lies at +x of the door, so the corridor side is -x.
  EXPECT_NEAR(b.doors()[0].to_corridor.x(), -1.0, 1e-12);
  EXPECT_EQ(b.rooms().size(), 2u);
  EXPECT_EQ(b.corridor_points_m().size(), 1u);

  const auto out = dir / "world_edge";
  const auto r = RunWayfinder({"world", "build", "--plan", plan.string(), "--annotations",
                               (dir / "by_edge.json").string(), "--scale-m-per-px", "0.02", "--out", out.string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("annotations by_edge.json: 4 nodes (1 doors, 2 rooms, 1 hallway; 1 repeated verbatim, "
                       "dropped), 2 edges (1 repeated, dropped), 1 nodes without edges; doors: 1 by edge (1 "
                       "unlike its name), 0 by name, 0 serving no room; scale [0.5, 1] (meaning undocumented, not used)"),
            std::string::npos)
      << r.out;
  EXPECT_TRUE(std::filesystem::exists(out / "sign_602.png"));
  EXPECT_FALSE(std::filesystem::exists(out / "sign_601.png"));

  const auto by_name = worlds::BuildingModel::FromPlanImage(plan, dir / "by_name.json", 0.02);
  ASSERT_EQ(by_name.doors().size(), 1u);
  EXPECT_EQ(by_name.doors()[0].room, "601");
  EXPECT_NEAR(by_name.doors()[0].to_corridor.x(), 1.0, 1e-12);
}

// The shipped CMU-Q graphs load; their counts, and the one door whose edge and name disagree.
TEST(WorldCli, CmuqAnnotationsLoad) {
  WF_REQUIRE_SHARED_DATA("floorplans_cmuq");
  const auto data = wftest::SharedDataDir() / "floorplans_cmuq";
  struct Expected {
    const char* file;
    size_t nodes;
    int repeated;
    size_t edges;
    int by_edge, by_name, none, unlike_name;
    double scale0;
  };
  for (const Expected& e : {Expected{"CS-Corridor.json", 58, 2, 54, 20, 3, 2, 1, 0.7717287488061128},
                            Expected{"Mini-corridor.json", 25, 1, 24, 9, 2, 0, 1, 0.2882968601332065},
                            Expected{"Student-Affairs.json", 181, 0, 191, 59, 0, 8, 3, 0.5159817351598174}}) {
    SCOPED_TRACE(e.file);
    const worlds::PlanAnnotations a = worlds::ReadPlanAnnotations(data / e.file);
    EXPECT_EQ(a.nodes.size(), e.nodes);
    EXPECT_EQ(a.repeated_nodes, e.repeated);
    EXPECT_EQ(a.edges.size(), e.edges);
    EXPECT_EQ(a.repeated_edges, 0);
    ASSERT_TRUE(a.scale.has_value());
    EXPECT_EQ(*a.scale, Eigen::Vector2d(e.scale0, 1.0));
    int by_edge = 0, by_name = 0, none = 0, unlike = 0;
    for (const auto& d : worlds::AssignDoors(a)) {
      by_edge += d.by == worlds::DoorAssignment::By::kEdge;
      by_name += d.by == worlds::DoorAssignment::By::kName;
      none += d.by == worlds::DoorAssignment::By::kNone;
      unlike += d.name_disagrees;
      if (std::string(e.file) == "CS-Corridor.json" && a.nodes[d.door].id == 141) {
        EXPECT_EQ(d.room, "1005");  // named "1016_door", drawn beside room 1005 and joined to it
      }
    }
    EXPECT_EQ(by_edge, e.by_edge);
    EXPECT_EQ(by_name, e.by_name);
    EXPECT_EQ(none, e.none);
    EXPECT_EQ(unlike, e.unlike_name);
  }
  const auto out = wftest::FreshTempDir("cmuq_cs");
  const auto r = RunWayfinder({"world", "build", "--plan", (data / "CS-corridor-labelled.png").string(),
                               "--annotations", (data / "CS-Corridor.json").string(), "--scale-m-per-px", "0.02",
                               "--out", out.string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("annotations CS-Corridor.json: 58 nodes (25 doors, 21 rooms, 12 hallway; 2 repeated "
                       "verbatim, dropped), 54 edges, 2 nodes without edges; doors: 20 by edge (1 unlike its "
                       "name), 3 by name, 2 serving no room"),
            std::string::npos)
      << r.out;
  EXPECT_TRUE(std::filesystem::exists(out / "sign_1005.png"));
}

TEST(WorldCli, MeshAndScaleFlagsAreFinite) {
  const Inputs in = WriteInputs("cli_flags");
  const auto out = (in.dir / "out").string();
  const auto plan = TwoRoomPlan(in.dir).string();
  std::ofstream(in.dir / "graph.json") << R"({"nodes":[{"id":1,"name":"601","x":100,"y":150}],"edges":[]})";
  const auto graph = (in.dir / "graph.json").string();
  for (const char* scale : {"nan", "-0.02", "2"}) {
    ExpectOneLineError(RunWayfinder({"world", "build", "--plan", plan, "--annotations", graph, "--scale-m-per-px",
                                     scale, "--out", out}),
                       "--scale-m-per-px = ");
  }
  for (const char* mesh : {"m.obj,nan,1", "m.obj,1,inf", "m.obj,1,2x", "m.obj,1,1,nan", "m.obj,1,1,0,-1"}) {
    ExpectOneLineError(RunWayfinder({"world", "build", "--plan", in.plan.string(), "--truth", in.truth.string(),
                                     "--mesh", mesh, "--out", out}),
                       std::string("--mesh = \"") + mesh + "\"");
  }
}

// A number too large for a double is nlohmann's out_of_range, not a parse_error: it once escaped the
// plan truth reader and exited 3 ("unexpected error"). Found by fuzz/plan_truth.
TEST(WorldCli, PlanTruthWithAnOverflowingNumberIsBadInput) {
  const Inputs in = WriteInputs("cli_truth_overflow");
  const auto bad = in.dir / "overflow.json";
  std::ofstream(bad) << R"({"image": {"width": 1e999, "height": 10}})";
  ExpectOneLineError(RunWayfinder({"world", "build", "--plan", in.plan.string(), "--truth", bad.string(), "--out",
                                   (in.dir / "out").string()}),
                     bad.string() + ": not valid JSON: [json.exception.out_of_range.406] number overflow");
}

}  // namespace
