// Episode suites: the generated file loads strictly and names only labels its floors have, is the
// same for the same seed, samples inside the stated ranges; suite files are read strictly; the
// aggregates and the JUnit XML of a batch.
#include "scenarios/suite.h"

#include <gtest/gtest.h>

#include <set>

#include "common/error.h"
#include "scenarios/runner.h"
#include "scenarios/scenario.h"
#include "worlds/plan_generator.h"

namespace scenarios {
namespace {

TEST(SuiteGenerate, SameSeedSameFileAndEveryEpisodeLoadsWithLabelsItsFloorHas) {
  SuiteGenerateOptions o;
  o.seed = 5;
  o.floors = 4;
  o.episodes_per_floor = 3;
  o.rooms_min = 16;
  o.rooms_max = 24;
  const std::string a = GenerateSuite(o, "test"), b = GenerateSuite(o, "test");
  EXPECT_EQ(a, b);
  o.seed = 6;
  EXPECT_NE(GenerateSuite(o, "test"), a);
  const std::vector<Scenario> all = ParseScenarios(a, "/tmp/s.yaml");
  ASSERT_EQ(all.size(), 12u);
  std::set<std::string> layouts, ids;
  int obstacles = 0;
  for (const Scenario& s : all) {
    EXPECT_TRUE(s.episode);
    ids.insert(s.name);
    layouts.insert(s.layout);
    EXPECT_GE(s.rooms, 16);
    EXPECT_LE(s.rooms, 24);
    EXPECT_EQ(s.rooms % 2, 0);
    EXPECT_GE(s.speed_mps, 1.0);
    EXPECT_LE(s.speed_mps, 1.4);
    EXPECT_GE(s.perception_sigma_deg, 5.0);
    EXPECT_LE(s.perception_sigma_deg, 15.0);
    EXPECT_GE(s.latency_s, 0.25);
    EXPECT_LE(s.latency_s, 0.6);
    EXPECT_NE(s.start_label, s.goal) << s.name;
    obstacles += static_cast<int>(s.obstacles.size());
    // The labels are the floor's own: regenerate it and look them up.
    const worlds::GeneratedPlan g = worlds::GeneratePlan(PlanOptionsFor(s));
    const worlds::Room* goal = g.truth.FindRoom(s.goal);
    ASSERT_NE(goal, nullptr) << s.name << ": " << s.goal;
    EXPECT_GE(goal->door_id, 0);
    if (s.start_label != "EXIT") {
      EXPECT_NE(g.truth.FindRoom(s.start_label), nullptr) << s.name;
    }
  }
  EXPECT_EQ(ids.size(), 12u);
  EXPECT_EQ(layouts, (std::set<std::string>{"double", "L", "T", "loop"})) << "every layout";
  EXPECT_GT(obstacles, 0);
}

TEST(SuiteGenerate, BadOptionsNameTheFlag) {
  SuiteGenerateOptions o;
  o.floors = 0;
  EXPECT_THROW(GenerateSuite(o, ""), wf::InputError);
  o = {};
  o.speed_mps = {1.4, 1.0};
  try {
    GenerateSuite(o, "");
    FAIL();
  } catch (const wf::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("--speed = 1.4,1: must be MIN,MAX with MIN <= MAX"), std::string::npos)
        << e.what();
  }
}

constexpr char kEpisode[] = R"(    world: {generate: {seed: 2, layout: double, rooms: 20}}
    start: {x: 64.2, y: 8.95, heading_deg: 180}
    goal: "603"
)";

TEST(SuiteFile, EpisodesAreReadStrictlyAndNamedInMessages) {
  const std::string ok = std::string("episodes:\n  - id: a\n") + kEpisode + "  - id: b-2\n" + kEpisode +
                         "    walker: {latency_s: 0.7}\n";
  const std::vector<Scenario> s = ParseScenarios(ok, "/tmp/suite.yaml");
  ASSERT_EQ(s.size(), 2u);
  EXPECT_EQ(s[0].name, "a");
  EXPECT_EQ(s[1].name, "b-2");
  EXPECT_DOUBLE_EQ(s[1].latency_s, 0.7);
  // A plain scenario file is one scenario named by its file, not an episode.
  const std::vector<Scenario> plain = ParseScenarios(std::string(kEpisode), "/tmp/plain.yaml");
  ASSERT_EQ(plain.size(), 1u);
  EXPECT_FALSE(plain[0].episode);
  EXPECT_EQ(plain[0].name, "plain");

  const auto message = [](const std::string& text) {
    try {
      ParseScenarios(text, "/tmp/suite.yaml");
    } catch (const wf::InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message(std::string("episodes:\n  - id: a\n") + kEpisode + "    walker: {latency: 1}\n")
                .find("/tmp/suite.yaml: episode a: walker.latency: unknown key"),
            std::string::npos);
  EXPECT_NE(message(std::string("episodes:\n  - id: a\n") + kEpisode + "  - id: a\n" + kEpisode)
                .find("episodes[1].id = a: given twice (lines 2 and 6)"),
            std::string::npos);
  EXPECT_NE(message(std::string("episodes:\n  -") + std::string(kEpisode).substr(3)).find("episodes[0].id: missing"), std::string::npos)
      << message(std::string("episodes:\n  -") + std::string(kEpisode).substr(3));
  EXPECT_NE(message(std::string("episodes:\n  - id: a/b\n") + kEpisode).find("episodes[0].id = a/b: must be"),
            std::string::npos);
  EXPECT_NE(message("episodes: []\n").find("episodes: must be a non-empty list"), std::string::npos);
  EXPECT_NE(message(std::string("episode:\n  - id: a\n") + kEpisode).find("unknown key"), std::string::npos);
}

TEST(SuiteTotals, WilsonIntervalMatchesTheClosedForm) {
  const Range r = WilsonInterval(9, 10);
  EXPECT_NEAR(r.min, 0.5958, 1e-4);
  EXPECT_NEAR(r.max, 0.9821, 1e-4);
  const Range all = WilsonInterval(200, 200);
  EXPECT_NEAR(all.max, 1.0, 1e-12);
  EXPECT_NEAR(all.min, 0.9812, 1e-4) << "200 of 200 is not proof of 100 %";
  EXPECT_EQ(WilsonInterval(0, 0).max, 0.0);
}

TEST(SuiteTotals, AggregatesCountWhatTheRunsDid) {
  const auto run = [](const char* name, int code, bool success, double spl, double path, double sim, int obstacle,
                      int scrapes, int messages) {
    SuiteRun r;
    r.name = name;
    r.exit_code = code;
    r.has_metrics = true;
    r.success = success;
    r.spl = spl;
    r.path_length_m = path;
    r.sim_time_s = sim;
    r.real_time_factor = 2.0;
    r.obstacle_collisions = obstacle;
    r.scrapes = scrapes;
    r.voice_messages = messages;
    r.outcome = success ? "arrived" : "time_limit";
    if (code == 1) r.failed_criteria = {"goal not reached <&>"};
    return r;
  };
  std::vector<SuiteRun> runs = {run("a", 0, true, 0.9, 40, 40, 0, 1, 10), run("b", 1, false, 0.0, 60, 80, 1, 2, 20)};
  SuiteRun error;
  error.name = "c";
  error.exit_code = 2;
  runs.push_back(error);
  const SuiteTotals t = Aggregate(runs, 100.0, 2);
  EXPECT_EQ(t.episodes, 3);
  EXPECT_EQ(t.passed, 1);
  EXPECT_EQ(t.failed, 1);
  EXPECT_EQ(t.errors, 1);
  EXPECT_DOUBLE_EQ(t.success_rate, 0.5) << "of the runs with metrics";
  EXPECT_DOUBLE_EQ(t.spl_mean, 0.45);
  EXPECT_DOUBLE_EQ(t.obstacle_collisions_per_episode, 0.5);
  EXPECT_DOUBLE_EQ(t.scrapes_per_100m, 3.0);  // 3 in 100 m
  EXPECT_DOUBLE_EQ(t.messages_per_minute, 15.0);  // 30 in 2 minutes
  EXPECT_DOUBLE_EQ(t.real_time_factor, 2.0);
  EXPECT_DOUBLE_EQ(t.episodes_per_core_hour, 3 / (200.0 / 3600.0));
  const std::string x = JunitXml("s", runs, 100.0);
  EXPECT_NE(x.find("<testsuite name=\"s\" tests=\"3\" failures=\"1\" errors=\"1\" skipped=\"0\""), std::string::npos) << x;
  EXPECT_NE(x.find("<testcase classname=\"s\" name=\"a\" time=\"40.000\"/>"), std::string::npos) << x;
  EXPECT_NE(x.find("<failure message=\"goal not reached &lt;&amp;&gt;\""), std::string::npos) << x;
  EXPECT_NE(x.find("<error message=\"exit status 2\" type=\"bad_input\"/>"), std::string::npos) << x;
}

TEST(SuiteTotals, MetricsAreReadBackFromTheirJson) {
  const SuiteRun r = SuiteRunFromMetricsJson(
      "x", 1,
      R"({"outcome": "arrived", "success": true, "spl": 0.8, "path_length_m": 12.5, "sim_time_s": 20,
          "real_time_factor": 3, "obstacle_collisions": 1, "scrapes": 2, "voice_messages": 7,
          "failed_criteria": ["1 obstacle collisions > max_obstacle_collisions 0"]})");
  EXPECT_TRUE(r.has_metrics);
  EXPECT_EQ(r.obstacle_collisions, 1);
  EXPECT_EQ(r.scrapes, 2);
  EXPECT_EQ(r.voice_messages, 7);
  EXPECT_DOUBLE_EQ(r.path_length_m, 12.5);
  ASSERT_EQ(r.failed_criteria.size(), 1u);
  EXPECT_FALSE(SuiteRunFromMetricsJson("y", 2, "{truncated").has_metrics);
}

}  // namespace
}  // namespace scenarios
