// `wayfinder plan parse|route|eval` on bad input: one-line errors, non-zero exit, no crash.
#include <gtest/gtest.h>

#include <fstream>

#include <opencv2/imgcodecs.hpp>

#include "tests/support/test_support.h"

namespace {

using wftest::RunWayfinder;

void ExpectError(const wftest::CommandResult& r, int code, const std::string& needle) {
  EXPECT_EQ(r.exit_code, code) << r.err;
  EXPECT_EQ(r.err.rfind("wayfinder: ", 0), 0u) << r.err;
  EXPECT_NE(r.err.find(needle), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
}

TEST(PlanCli, BadInputGivesOneLineErrors) {
  const auto dir = wftest::FreshTempDir("plan_bad");
  const std::string out = (dir / "schema.json").string();
  ExpectError(RunWayfinder({"plan", "parse", (dir / "none.png").string(), "--out", out}), 2, "no such image");
  std::ofstream((dir / "empty.png").string()).close();
  ExpectError(RunWayfinder({"plan", "parse", (dir / "empty.png").string(), "--out", out}), 2, "not a readable image");
  // Too small to hold a plan: a one-line message, exit 2 (a 1x1 image once ended in an OpenCV
  // assertion with exit 3).
  for (const cv::Size size : {cv::Size(1, 1), cv::Size(7, 5), cv::Size(400, 31)}) {
    const std::string tiny = (dir / "tiny.png").string();
    cv::imwrite(tiny, cv::Mat(size, CV_8UC1, cv::Scalar(255)));
    ExpectError(RunWayfinder({"plan", "parse", tiny, "--out", out}), 2, "too small to hold a plan (at least 32x32");
  }
  cv::imwrite((dir / "blank.png").string(), cv::Mat(200, 300, CV_8UC1, cv::Scalar(255)));
  ExpectError(RunWayfinder({"plan", "parse", (dir / "blank.png").string(), "--out", out}), 2, "no room numbers found");
  EXPECT_FALSE(std::filesystem::exists(out));
  std::ofstream(out) << "{\"image\": {\"width\": 10, \"height\": 10}, \"scale_m_per_px\": null, \"rooms\": [],"
                        " \"landmarks\": [], \"graph\": {\"nodes\": [], \"edges\": []}, \"extra\": 1}";
  ExpectError(RunWayfinder({"plan", "route", out, "--from", "1", "--to", "2"}), 2, "extra: unknown key");
  std::ofstream(out) << "{\"image\": {\"width\": 10, \"height\": 10}, \"scale_m_per_px\": null, \"rooms\": [],"
                        " \"landmarks\": [], \"graph\": {\"nodes\": [{\"id\": 0, \"kind\": \"room\", \"label\": \"1013\","
                        " \"px\": [1, 1]}], \"edges\": []}}";
  ExpectError(RunWayfinder({"plan", "route", out, "--from", "1031", "--to", "1013"}), 2, "closest known: 1013");
  ExpectError(RunWayfinder({"plan", "eval", "--cmuq", (dir / "nowhere").string()}), 2, "must be a folder");
  ExpectError(RunWayfinder({"plan", "eval", "--generated", "1", "--layout", "Z"}), 2, "--layout = \"Z\"");
  ExpectError(RunWayfinder({"plan", "eval", "--generated", "1", "--rooms", "3"}), 2, "--rooms = 3");
}

// plan eval --cmuq reads each graph with the strict CMU-Q reader (worlds::ReadPlanAnnotations): a graph
// whose edge names a missing node is refused, naming the file and the JSON path, before any parse.
TEST(PlanCli, EvalCmuqReadsGraphsStrictly) {
  const auto dir = wftest::FreshTempDir("plan_eval_cmuq");
  cv::imwrite((dir / "Tiny-labelled.png").string(), cv::Mat(200, 300, CV_8UC1, cv::Scalar(255)));
  std::ofstream(dir / "Tiny.json") << R"({"nodes": [{"id": 1, "name": "1013", "x": 10, "y": 20}],)"
                                      R"( "edges": [{"id_1": 1, "id_2": 9}]})";
  ExpectError(RunWayfinder({"plan", "eval", "--cmuq", dir.string()}), 2,
              "Tiny.json: edges[0].id_2: 9: no node with this id");
  std::ofstream(dir / "Tiny.json") << R"({"nodes": [{"id": 1, "name": "1013", "x": 10, "y": 20, "z": 0}],)"
                                      R"( "edges": []})";
  ExpectError(RunWayfinder({"plan", "eval", "--cmuq", dir.string()}), 2, "Tiny.json: nodes[0].z: unknown key");
}

TEST(PlanCli, EvalOnAGeneratedPlanWritesScores) {
  const auto dir = wftest::FreshTempDir("plan_eval_gen");
  const std::string out = (dir / "scores.json").string();
  const auto r = RunWayfinder({"plan", "eval", "--generated", "1", "--seed", "3", "--rooms", "10", "--out", out});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("seed 3 double solid"), std::string::npos) << r.out;
  std::ifstream in(out);
  const std::string json((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(json.find("\"summary\""), std::string::npos);
  EXPECT_NE(json.find("\"truth_rooms\": 10"), std::string::npos) << json;
}

TEST(PlanCli, ParsesAndRoutesTheRealPlan) {
  WF_REQUIRE_SHARED_DATA("floorplans_cmuq");
  const auto dir = wftest::FreshTempDir("plan_real");
  const std::string out = (dir / "schema.json").string();
  const auto p = RunWayfinder({"plan", "parse", (wftest::SharedDataDir() / "floorplans_cmuq/Mini-corridor-labelled.png").string(),
                               "--scale-m-per-px", "0.02", "--out", out, "--overlay", (dir / "o.png").string()});
  ASSERT_EQ(p.exit_code, 0) << p.err;
  EXPECT_TRUE(std::filesystem::exists(dir / "o.png"));
  const auto r = RunWayfinder({"plan", "route", out, "--from", "1004", "--to", "1006"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("arrive at 1006"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find(" m"), std::string::npos) << r.out;
}

// A landmark printed twice (an EXIT at each end of the corridor) is two nodes: `plan route` takes
// the one nearer the other end and says so; the first EXIT in the file is the far one.
TEST(PlanCli, RoutesToTheNearestOfSeveralExits) {
  const auto dir = wftest::FreshTempDir("plan_exits");
  const std::string schema = (dir / "schema.json").string();
  std::ofstream(schema) << R"({"image": {"width": 120, "height": 40}, "scale_m_per_px": 0.1,
    "rooms": [{"label": "1013", "label_px": [10, 0], "door_px": null, "entry_px": null}],
    "landmarks": [{"kind": "EXIT", "label": "EXIT", "px": [100, 20]}, {"kind": "EXIT", "label": "EXIT", "px": [0, 20]}],
    "graph": {"nodes": [{"id": 0, "kind": "room", "label": "1013", "px": [10, 0]},
                        {"id": 1, "kind": "hallway", "label": "", "px": [10, 10]},
                        {"id": 2, "kind": "hallway", "label": "", "px": [0, 10]},
                        {"id": 3, "kind": "hallway", "label": "", "px": [100, 10]},
                        {"id": 4, "kind": "landmark", "label": "EXIT", "px": [100, 20]},
                        {"id": 5, "kind": "landmark", "label": "EXIT", "px": [0, 20]}],
              "edges": [[0, 1, 10], [1, 2, 10], [1, 3, 90], [3, 4, 10], [2, 5, 10]]}})";
  const auto to = RunWayfinder({"plan", "route", schema, "--from", "1013", "--to", "exit"});
  ASSERT_EQ(to.exit_code, 0) << to.err;
  EXPECT_NE(to.out.find("exit: the one at 0,20 px (nearest of 2)"), std::string::npos) << to.out;
  EXPECT_NE(to.out.find("route: 3.0 m"), std::string::npos) << to.out;
  EXPECT_EQ(to.out.find('#'), std::string::npos) << to.out;  // no temporary names
  const auto from = RunWayfinder({"plan", "route", schema, "--from", "EXIT", "--to", "1013"});
  ASSERT_EQ(from.exit_code, 0) << from.err;
  EXPECT_NE(from.out.find("route: 3.0 m"), std::string::npos) << from.out;
}

}  // namespace
